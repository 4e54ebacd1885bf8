// SceneRenderer headless: frames are not blank, the arm is in the picture, a moving expert's
// frames differ, and bad cameras and sizes are refused.
#include "tdes/viz/scene_renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "tdes/core/error.h"
#include "tdes/env/registry.h"
#include "tdes/eval/evaluate.h"
#include "tdes/viz/rollout_video.h"

namespace tdes {
namespace {

constexpr RenderSize kSmall{96, 72};

// the fraction of pixels whose colour differs by more than a rounding step in any channel
double DifferentPixels(const Image& a, const Image& b) {
  EXPECT_EQ(a.rgb.size(), b.rgb.size());
  int differ = 0;
  for (std::size_t p = 0; p + 2 < a.rgb.size(); p += 3) {
    for (int c = 0; c < 3; ++c) {
      if (std::abs(int{a.rgb[p + c]} - int{b.rgb[p + c]}) > 8) {
        ++differ;
        break;
      }
    }
  }
  return differ / static_cast<double>(a.rgb.size() / 3);
}

// the pose of the first evaluation episode's steps under the task's scripted expert
std::vector<RecordedStep> ExpertSteps(const TaskEntry& task, const SharedModel& model) {
  EpisodeRecorder recorder(model.get(), 1);
  Evaluate(task, model, ScriptedPolicy(),
           {.episodes = 1, .seed = 3, .threads = 1, .watcher = &recorder});
  return recorder.episodes().front().steps;
}

TEST(SceneRenderer, EveryTaskFrameIsNotBlankAndShowsTheArm) {
  for (const TaskEntry& task : Tasks()) {
    SCOPED_TRACE(task.spec.name);
    const SharedModel model = LoadTaskModel(task);
    // a randomized first pose of the task
    VecEnv envs(task, model, 1, 3, Stream::kEvalEnv, 1);
    envs.Reset();
    std::vector<double> pose(PoseSize(model.get()));
    CapturePose(model.get(), envs.env(0).data(), pose);
    SceneRenderer renderer(model.get(), kDefaultCamera, kSmall);
    renderer.SetPose(pose);
    const Image frame = renderer.Render();
    ASSERT_EQ(frame.rgb.size(), std::size_t{kSmall.width * kSmall.height * 3});
    // not blank: no one colour covers 80% of the picture, and it has a dozen colours or more
    std::vector<int> count(1 << 15, 0);
    for (std::size_t p = 0; p < frame.rgb.size(); p += 3) {
      ++count[(frame.rgb[p] >> 3) << 10 | (frame.rgb[p + 1] >> 3) << 5 | frame.rgb[p + 2] >> 3];
    }
    const int pixels = kSmall.width * kSmall.height;
    EXPECT_LT(*std::max_element(count.begin(), count.end()), 0.8 * pixels);
    EXPECT_GE(std::count_if(count.begin(), count.end(), [](int c) { return c > 0; }), 12);
    // the arm is in the picture: hiding the robot's geom group changes a visible part of it
    renderer.SetGroupVisible(SceneRenderer::kRobotGroup, false);
    const Image no_arm = renderer.Render();
    EXPECT_GT(DifferentPixels(frame, no_arm), 0.02);
    renderer.SetGroupVisible(SceneRenderer::kRobotGroup, true);
    EXPECT_EQ(DifferentPixels(frame, renderer.Render()), 0.0);  // the same pose, the same frame
  }
}

TEST(SceneRenderer, MovingExpertFramesDiffer) {
  const TaskEntry& task = FindTask("lift_cube");
  const SharedModel model = LoadTaskModel(task);
  const std::vector<RecordedStep> steps = ExpertSteps(task, model);
  ASSERT_EQ(static_cast<int>(steps.size()), task.spec.episode_steps);
  SceneRenderer renderer(model.get(), kDefaultCamera, kSmall);
  std::vector<Image> frames;
  for (int t : {0, 60, 120, 249}) {
    renderer.SetPose(steps[t].pose);
    frames.push_back(renderer.Render());
  }
  for (std::size_t k = 1; k < frames.size(); ++k) {
    EXPECT_GT(DifferentPixels(frames[k - 1], frames[k]), 0.005) << "frame " << k;
  }
}

TEST(SceneRenderer, OverlayDrawsText) {
  const TaskEntry& task = FindTask("reach");
  const SharedModel model = LoadTaskModel(task);
  SceneRenderer renderer(model.get(), kDefaultCamera, {320, 240});
  const Image plain = renderer.Render();
  const Image text = renderer.Render("episode\nstep", "1 / 1\n7 / 250");
  EXPECT_GT(DifferentPixels(plain, text), 0.005);
}

TEST(SceneRenderer, RefusesUnknownCamerasAndBadSizes) {
  const TaskEntry& task = FindTask("reach");
  const SharedModel model = LoadTaskModel(task);
  EXPECT_THROW(SceneRenderer(model.get(), "nope", kSmall), UsageError);
  EXPECT_THROW(SceneRenderer(model.get(), kDefaultCamera, {0, 72}), UsageError);
  EXPECT_THROW(SceneRenderer(model.get(), kDefaultCamera, {kMaxRenderSize + 1, 72}), UsageError);
}

}  // namespace
}  // namespace tdes
