#include "tdes/viz/rollout_video.h"

#include <cstdio>

#include "tdes/core/error.h"
#include "tdes/viz/mp4_writer.h"

namespace tdes {

EpisodeRecorder::EpisodeRecorder(const mjModel* model, int episodes)
    : model_(model), episodes_(std::max(0, episodes)) {
  for (int k = 0; k < static_cast<int>(episodes_.size()); ++k) episodes_[k].index = k;
}

int EpisodeRecorder::Watched(int env) const {
  const int k = slots_[env].finished * num_envs_ + env;
  return k < static_cast<int>(episodes_.size()) ? k : -1;
}

void EpisodeRecorder::OnState(int env, const MjEnv& state) {
  if (Watched(env) < 0) return;
  Slot& slot = slots_[env];
  slot.step.pose.resize(PoseSize(model_));
  CapturePose(model_, state.data(), slot.step.pose);
  slot.step.diagnostics.clear();
  state.Diagnose(slot.step.diagnostics);
  if (slot.step.diagnostics.size() > kOverlayDiagnostics) {
    slot.step.diagnostics.resize(kOverlayDiagnostics);
  }
  slot.pending = true;
}

void EpisodeRecorder::OnStart(const VecEnv& envs) {
  num_envs_ = envs.num_envs();
  slots_.assign(num_envs_, Slot{});
}

void EpisodeRecorder::OnStep(const VecEnv& envs) {
  for (int i = 0; i < envs.num_envs(); ++i) {
    Slot& slot = slots_[i];
    const int k = Watched(i);
    slot.ret += envs.rewards()[i];
    if (k >= 0 && slot.pending) {
      slot.step.reward = envs.rewards()[i];
      slot.step.ret = slot.ret;
      slot.step.success = envs.success()[i] != 0;
      episodes_[k].steps.push_back(slot.step);
    }
    slot.pending = false;
    if (envs.terminated()[i] || envs.truncated()[i]) {
      ++slot.finished;
      slot.ret = 0.0;
    }
  }
}

Overlay StepOverlay(const RecordedEpisode& episode, int step_index, int episode_steps,
                    int episodes) {
  const RecordedStep& step = episode.steps.at(step_index);
  Overlay o;
  o.names = "episode\nstep\nreward\nreturn";
  char values[160];
  std::snprintf(values, sizeof values, "%d / %d\n%d / %d\n%.4f\n%.3f", episode.index + 1, episodes,
                step_index + 1, episode_steps, step.reward, step.ret);
  o.values = values;
  for (const Diagnostic& d : step.diagnostics) {
    o.names += '\n';
    o.names += d.name;
    std::snprintf(values, sizeof values, "\n%.4g", d.value);
    o.values += values;
  }
  if (step.success) {
    o.names += "\nsuccess";
    o.values += "\nyes";
  }
  return o;
}

RolloutVideo::RolloutVideo(const TaskEntry& task, const SharedModel& model,
                           const VideoOptions& options)
    : spec_(task.spec),
      options_(options),
      renderer_((Check(options), model.get()), options.camera, options.size),
      recorder_(model.get(), options.episodes) {
  FindFfmpeg();
}

void RolloutVideo::Check(const VideoOptions& options) {
  if (options.episodes <= 0) {
    throw UsageError("--video-episodes must be positive, got " + std::to_string(options.episodes));
  }
  if (options.size.width % 2 != 0 || options.size.height % 2 != 0) {
    throw UsageError("an H.264 video (yuv420p) needs an even width and height, got " +
                     std::to_string(options.size.width) + "x" +
                     std::to_string(options.size.height));
  }
  CheckWritableOutput(options.path);
}

int RolloutVideo::Write() {
  Mp4Writer video(options_.path, options_.size.width, options_.size.height,
                  1.0 / spec_.control_dt());
  const int episodes = static_cast<int>(recorder_.episodes().size());
  for (const RecordedEpisode& episode : recorder_.episodes()) {
    for (int t = 0; t < static_cast<int>(episode.steps.size()); ++t) {
      renderer_.SetPose(episode.steps[t].pose);
      const Overlay o = StepOverlay(episode, t, spec_.episode_steps, episodes);
      video.Write(renderer_.Render(o.names, o.values));
    }
  }
  video.Finish();
  return video.frames();
}

void RenderStill(const TaskEntry& task, const SharedModel& model, const BatchPolicy& policy,
                 const StillOptions& options) {
  CheckWritableOutput(options.path);
  SceneRenderer renderer(model.get(), options.camera, options.size, SceneRenderer::Quality::kFine);
  EpisodeRecorder recorder(model.get(), 1);
  EvalOptions eval;
  eval.episodes = 1;
  eval.seed = options.seed;
  eval.threads = 1;
  eval.curriculum = options.curriculum;
  eval.watcher = &recorder;
  Evaluate(task, model, policy, eval);
  const std::vector<RecordedStep>& steps = recorder.episodes().front().steps;
  if (steps.empty()) throw RuntimeError("the episode recorded no stable step");
  const int n = static_cast<int>(steps.size());
  if (options.step == 0 || options.step > n || options.step < -1) {
    throw UsageError("--step must be in 1.." + std::to_string(n) + ", got " +
                     std::to_string(options.step));
  }
  renderer.SetPose(steps[options.step < 0 ? n - 1 : options.step - 1].pose);
  WritePng(options.path, renderer.Render());
}

}  // namespace tdes
