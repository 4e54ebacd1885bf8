// TD-ES refines a deliberately undertrained PPO policy on reach (label long, outside the default
// suite): the "ES improves an undertrained reach policy within a small budget".
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "tdes/core/checkpoint.h"
#include "tdes/env/registry.h"
#include "tdes/es/refine_run.h"
#include "tdes/eval/evaluate.h"
#include "tdes/exp/train.h"
#include "tdes/nn/policy.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

EvalResult MeanActionEval(const fs::path& checkpoint, const Config& cfg) {
  const TaskEntry& task = FindTask("reach");
  const EvalOptions eo{.episodes = 200, .seed = cfg.eval.seed, .threads = 2};
  return EvaluateMeanActions(task, LoadTaskModel(task), PolicyFromCheckpoint(LoadCheckpoint(checkpoint)),
                             eo);
}

TEST(EsLong, TdesImprovesAnUndertrainedReachPpoPolicy) {
  const fs::path root = fs::temp_directory_path() / ("tdes_long_es_reach_" + std::to_string(::getpid()));
  // PPO hands over after 40% of a 1.2M-step budget, long before it solves the task; TD-ES with
  // configs/reach.yaml's ES settings spends the remaining 720k steps (about 45 generations)
  const Config cfg = LoadConfig(fs::path(TDES_SOURCE_DIR) / "configs" / "reach.yaml",
                                {"threads=2", "budget.total_env_steps=1200000",
                                 "budget.handoff.success_rate=1.0", "budget.handoff.max_fraction=0.4",
                                 "ppo.eval_every=0", "es.method=tdes"});
  TrainOptions t;
  t.config = cfg;
  t.out = root / "ppo";
  t.log_every_seconds = 60.0;
  const TrainResult ppo = RunTraining(t);
  ASSERT_EQ(ppo.reason, StopReason::kMaxFraction);

  RefineOptions r;
  r.config = cfg;
  r.from = ppo.checkpoint;
  r.out = root / "tdes";
  r.log_every_seconds = 60.0;
  const RefineResult es = RunRefinement(r);
  EXPECT_GT(es.generations, 30);

  const EvalResult before = MeanActionEval(ppo.checkpoint, cfg);
  const EvalResult after = MeanActionEval(es.checkpoint, cfg);
  std::printf("reach mean-action eval, 200 episodes: PPO at %lld steps: success %.3f, return %.3f; "
              "after TD-ES (%lld generations, %lld steps): success %.3f, return %.3f\n",
              static_cast<long long>(ppo.ppo_env_steps), before.success_rate, before.mean_return,
              static_cast<long long>(es.generations), static_cast<long long>(es.es_env_steps),
              after.success_rate, after.mean_return);
  RecordProperty("success_before", std::to_string(before.success_rate));
  RecordProperty("success_after", std::to_string(after.success_rate));
  // the same 200 eval episodes before and after (common random numbers): the refined policy earns
  // more (ES's objective; about +0.1 after 20 generations in trial runs) and succeeds no less often
  EXPECT_GE(after.mean_return, before.mean_return + 0.05);
  EXPECT_GE(after.success_rate, before.success_rate);
  fs::remove_all(root);
}

}  // namespace
}  // namespace tdes
