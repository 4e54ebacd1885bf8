// A checkpoint's policy as tdes-eval runs it, and the evaluation settings its run stored with it.
#pragma once

#include <cstdint>
#include <string>

#include "tdes/core/checkpoint.h"
#include "tdes/env/registry.h"
#include "tdes/eval/evaluate.h"

namespace tdes {

// How the checkpoint's policy acts: deterministic mean actions (how every checkpoint is
// measured), or its Gaussian draws with their deviation from the mean scaled by
// action_std_scale, on a noise stream of their own far above the eval env indices of `seed`.
struct CheckpointActions {
  bool stochastic = false;
  double action_std_scale = 1.0;  // != 1 only with stochastic
  std::uint64_t seed = 0;
};

// UsageError unless action_std_scale is finite, >= 0, and 1 without stochastic.
void CheckCheckpointActions(const CheckpointActions& actions);
BatchPolicy CheckpointBatchPolicy(const Checkpoint& ckpt, const CheckpointActions& actions);
// "checkpoint", "checkpoint-stochastic" or "checkpoint-stochastic-std-x<scale>"
std::string CheckpointPolicyName(const CheckpointActions& actions);

// The run's own eval.episodes and eval.seed (the given defaults where its stored config has
// none), and whether its last PPO iteration ran under the task's reward curriculum, so that
// returns are measured under the reward the policy was trained on last.
struct StoredEvalSettings {
  int episodes = 0;
  std::uint64_t seed = 0;
  bool curriculum = false;
};
StoredEvalSettings StoredEvalSettingsOf(const Checkpoint& ckpt, int default_episodes,
                                        std::uint64_t default_seed);

// UsageError naming `source` when the checkpoint's observation or action size is not the task's.
void RequireCheckpointFitsTask(const Checkpoint& ckpt, const TaskEntry& task,
                               const std::string& source);

}  // namespace tdes
