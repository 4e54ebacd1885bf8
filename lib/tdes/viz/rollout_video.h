// Pictures of evaluated episodes: tdes-eval policy --video and tdes-eval render.
//
// EpisodeRecorder watches an evaluation (EvalOptions::watcher) and keeps, for the first few
// episodes, the pose after every env step with that step's reward, return so far, success and
// the task's first diagnostics: the evaluated episodes themselves, so recording changes no
// number. The frames are rendered afterwards on the calling thread, one per env step (a
// 250-step episode is 250 frames), so the evaluation's timing excludes the rendering.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tdes/eval/evaluate.h"
#include "tdes/viz/image.h"
#include "tdes/viz/scene_renderer.h"

namespace tdes {

// The named camera every task scene has (assets/franka/*.xml): arm, object and target in view.
inline constexpr const char* kDefaultCamera = "overview";
// How many of the task's diagnostics (MjEnv::Diagnose, in its order) the overlay shows.
inline constexpr int kOverlayDiagnostics = 3;

struct RecordedStep {
  std::vector<double> pose;  // PoseSize values
  double reward = 0.0;
  double ret = 0.0;  // return so far, this step included
  bool success = false;
  std::vector<Diagnostic> diagnostics;  // the first kOverlayDiagnostics
};

struct RecordedEpisode {
  int index = 0;  // the evaluation's episode number (0-based)
  std::vector<RecordedStep> steps;
};

class EpisodeRecorder : public EpisodeWatcher {
 public:
  // records the evaluation's episodes 0 .. episodes - 1
  EpisodeRecorder(const mjModel* model, int episodes);

  void OnStart(const VecEnv& envs) override;
  void OnState(int env, const MjEnv& state) override;
  void OnStep(const VecEnv& envs) override;

  // the recorded episodes in the evaluation's order (complete once Evaluate returns)
  const std::vector<RecordedEpisode>& episodes() const { return episodes_; }

 private:
  struct Slot {
    bool pending = false;  // OnState saw this step
    RecordedStep step;
    int finished = 0;  // episodes this env has finished
    double ret = 0.0;
  };
  int Watched(int env) const;  // the episode env runs now if it is recorded, else -1

  const mjModel* model_;
  int num_envs_ = 0;
  std::vector<Slot> slots_;
  std::vector<RecordedEpisode> episodes_;
};

// The overlay of one step: names and values, one line each.
struct Overlay {
  std::string names, values;
};
Overlay StepOverlay(const RecordedEpisode& episode, int step_index, int episode_steps,
                    int episodes);

struct VideoOptions {
  std::filesystem::path path;
  std::string camera = kDefaultCamera;
  RenderSize size;
  int episodes = 1;  // the first episodes of the evaluation, one after the other
};

// tdes-eval policy --video: checks the options and the output path (UsageError), makes the
// renderer and finds ffmpeg (RuntimeError) before any episode runs; watcher() goes into the
// evaluation's EvalOptions, Write encodes the recorded episodes afterwards.
class RolloutVideo {
 public:
  RolloutVideo(const TaskEntry& task, const SharedModel& model, const VideoOptions& options);
  EpisodeWatcher* watcher() { return &recorder_; }
  // renders every recorded step and writes the MP4; returns the number of frames
  int Write();

 private:
  static void Check(const VideoOptions& options);  // UsageError for bad options or output path

  TaskSpec spec_;
  VideoOptions options_;
  SceneRenderer renderer_;
  EpisodeRecorder recorder_;
};

struct StillOptions {
  std::filesystem::path path;  // a .png
  std::string camera = kDefaultCamera;
  RenderSize size;
  std::uint64_t seed = 1000000;
  bool curriculum = false;
  int step = -1;  // the env step to show (1-based); -1 = the episode's last
};

// tdes-eval render: runs the evaluation's first episode (the test stream, options.seed) and
// writes the picture of one of its steps as a PNG, without overlay.
void RenderStill(const TaskEntry& task, const SharedModel& model, const BatchPolicy& policy,
                 const StillOptions& options);

}  // namespace tdes
