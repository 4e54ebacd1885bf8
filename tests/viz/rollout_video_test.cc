// EpisodeRecorder keeps the evaluated episodes themselves: watching changes no number, every
// env step is one frame, and episode k is the one the evaluation numbers k however episodes are
// dealt to envs.
#include "tdes/viz/rollout_video.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tdes/env/registry.h"

namespace tdes {
namespace {

TEST(EpisodeRecorder, RecordsTheEvaluatedEpisodesWithoutChangingThem) {
  const TaskEntry& task = FindTask("lift_cube");
  const SharedModel model = LoadTaskModel(task);
  const EvalOptions base{.episodes = 3, .seed = 11, .threads = 1, .max_envs = 2};
  const EvalResult plain = Evaluate(task, model, ScriptedPolicy(), base);

  EpisodeRecorder two_envs(model.get(), 3);
  EvalOptions watched = base;
  watched.watcher = &two_envs;
  const EvalResult r = Evaluate(task, model, ScriptedPolicy(), watched);
  EXPECT_EQ(r.success_rate, plain.success_rate);
  EXPECT_EQ(r.mean_return, plain.mean_return);
  EXPECT_EQ(r.std_return, plain.std_return);
  EXPECT_EQ(r.env_steps, plain.env_steps);

  ASSERT_EQ(two_envs.episodes().size(), 3u);
  double sum = 0.0;
  for (const RecordedEpisode& ep : two_envs.episodes()) {
    ASSERT_EQ(static_cast<int>(ep.steps.size()), task.spec.episode_steps);
    double ret = 0.0;
    for (const RecordedStep& s : ep.steps) ret += s.reward;
    EXPECT_EQ(ep.steps.back().ret, ret);
    EXPECT_EQ(static_cast<int>(ep.steps.back().diagnostics.size()), kOverlayDiagnostics);
    sum += ret;
  }
  EXPECT_NEAR(sum / 3.0, r.mean_return, 1e-12);

  // one env runs episodes 0, 1, 2 in its stream: its episode 1 is env 0's second episode, which
  // the two-env evaluation numbers 2
  EpisodeRecorder one_env(model.get(), 2);
  EvalOptions serial = base;
  serial.max_envs = 1;
  serial.watcher = &one_env;
  Evaluate(task, model, ScriptedPolicy(), serial);
  EXPECT_EQ(one_env.episodes()[0].steps.back().pose, two_envs.episodes()[0].steps.back().pose);
  EXPECT_EQ(one_env.episodes()[1].steps.back().pose, two_envs.episodes()[2].steps.back().pose);
  EXPECT_NE(two_envs.episodes()[1].steps.back().pose, two_envs.episodes()[2].steps.back().pose);
}

TEST(StepOverlay, NamesEpisodeStepRewardReturnDiagnosticsAndSuccess) {
  RecordedEpisode ep{.index = 1, .steps = {RecordedStep{}, RecordedStep{}}};
  ep.steps[1].reward = 0.5;
  ep.steps[1].ret = 1.25;
  ep.steps[1].success = true;
  ep.steps[1].diagnostics = {{"cube_height_m", 0.125}};
  const Overlay o = StepOverlay(ep, 1, 250, 3);
  EXPECT_EQ(o.names, "episode\nstep\nreward\nreturn\ncube_height_m\nsuccess");
  EXPECT_EQ(o.values, "2 / 3\n2 / 250\n0.5000\n1.250\n0.125\nyes");
  EXPECT_EQ(StepOverlay(ep, 0, 250, 3).names, "episode\nstep\nreward\nreturn");
}

}  // namespace
}  // namespace tdes
