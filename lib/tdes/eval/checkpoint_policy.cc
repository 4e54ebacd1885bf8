#include "tdes/eval/checkpoint_policy.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include "tdes/core/config.h"
#include "tdes/core/error.h"
#include "tdes/core/rng.h"
#include "tdes/nn/policy.h"

namespace tdes {

void CheckCheckpointActions(const CheckpointActions& a) {
  if (!(a.action_std_scale >= 0.0) || !std::isfinite(a.action_std_scale) ||
      (a.action_std_scale != 1.0 && !a.stochastic)) {
    throw UsageError("--action-std-scale needs --stochastic and a finite value >= 0, got " +
                     std::to_string(a.action_std_scale));
  }
}

BatchPolicy CheckpointBatchPolicy(const Checkpoint& ckpt, const CheckpointActions& a) {
  CheckCheckpointActions(a);
  auto net = std::make_shared<Policy>(PolicyFromCheckpoint(ckpt));
  auto ws = std::make_shared<PolicyBuffers>();
  auto rng = std::make_shared<Rng>(a.seed, Stream::kEvalEnv, 0xFFFFFFFF00000000ull);
  auto mean = std::make_shared<RowMatrix>();
  return [net, ws, rng, mean, a](VecEnv&, const RowMatrix& obs, RowMatrix& actions) {
    if (!a.stochastic) {
      net->Act(obs, actions, *ws);
      return;
    }
    net->Sample(obs, actions, *rng, *ws);
    if (a.action_std_scale != 1.0) {  // the same draws, their deviation from the mean scaled
      net->Act(obs, *mean, *ws);
      actions = *mean + a.action_std_scale * (actions - *mean);
    }
  };
}

std::string CheckpointPolicyName(const CheckpointActions& a) {
  std::string name = a.stochastic ? "checkpoint-stochastic" : "checkpoint";
  if (a.action_std_scale != 1.0) {
    char scale[32];
    std::snprintf(scale, sizeof scale, "-std-x%g", a.action_std_scale);
    name += scale;
  }
  return name;
}

StoredEvalSettings StoredEvalSettingsOf(const Checkpoint& ckpt, int default_episodes,
                                        std::uint64_t default_seed) {
  // read leniently: a checkpoint of an older build may lack keys (or hold ones since removed)
  const nlohmann::json eval = ckpt.config.value("eval", nlohmann::json::object());
  StoredEvalSettings s;
  s.episodes = eval.value("episodes", default_episodes);
  s.seed = eval.value("seed", default_seed);
  Config run;
  run.env.curriculum_env_steps = ckpt.config.value("env", nlohmann::json::object())
                                     .value("curriculum_env_steps", std::int64_t{0});
  s.curriculum = CurriculumActive(run, ckpt.env_steps.ppo);
  return s;
}

void RequireCheckpointFitsTask(const Checkpoint& ckpt, const TaskEntry& task,
                               const std::string& source) {
  if (task.spec.obs_dim != ckpt.obs_dim || task.spec.action_dim != ckpt.action_dim) {
    throw UsageError(
        source + ": policy maps " + std::to_string(ckpt.obs_dim) + " observations to " +
        std::to_string(ckpt.action_dim) + " actions, but task '" + task.spec.name + "' has " +
        std::to_string(task.spec.obs_dim) + " and " + std::to_string(task.spec.action_dim));
  }
}

}  // namespace tdes
