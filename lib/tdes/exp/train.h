// tdes-train's library entry point: a PPO run in a run folder, with checkpoints, handoff,
// interruption and resume.
//
// Run folder: config.yaml (resolved), metrics.jsonl (one object per iteration), train.log,
// summary.json and checkpoints/ with latest.ckpt (every ppo.checkpoint_every iterations, on
// interruption and at the end), final.ckpt (the end of the PPO stage) and handoff.ckpt (when a
// handoff criterion fired). An existing folder is reused only with resume (continue from
// latest.ckpt) or replaced only with force, under the rules of tdes/core/run_folder.h; the run
// holds the folder's lock while it runs.
// Resume accepts a config that differs from the stored one only in budget.*, threads, es.* and
// eval.*; same threads give a bit-identical continuation.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "tdes/core/config.h"
#include "tdes/core/run_folder.h"
#include "tdes/exp/handoff.h"

namespace tdes {

struct TrainOptions {
  Config config;
  std::filesystem::path out;
  bool resume = false;
  bool force = false;
  // polled after every iteration; a signal number (not 0): checkpoint and return interrupted
  std::function<int()> stop_requested;
  bool progress_line = false;       // live \r line (a terminal) instead of periodic log lines
  double log_every_seconds = 10.0;  // plain progress lines
};

struct TrainResult {
  StopReason reason = StopReason::kNone;  // kNone when interrupted
  bool interrupted = false;
  std::int64_t iterations = 0;
  std::int64_t ppo_env_steps = 0;
  double rolling_success = 0.0;
  std::filesystem::path checkpoint;  // handoff.ckpt, final.ckpt or (interrupted) latest.ckpt
};

TrainResult RunTraining(const TrainOptions& options);

// The run folder RunTraining takes (kind train, options.out, resume and force).
RunFolderRequest TrainFolderRequest(const TrainOptions& options);

// The key path of the first PPO-relevant difference between two configs ("" when none):
// task, seed, env.*, ppo.*.
std::string ResumeIncompatibility(const Config& stored, const Config& requested);

}  // namespace tdes
