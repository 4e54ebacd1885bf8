// peg_insert's scripted expert over 100 randomized episodes (label long, outside the default
// suite; tests/env/peg_insert_test.cc runs 30)
#include <gtest/gtest.h>

#include "tdes/core/mujoco.h"
#include "tdes/env/registry.h"
#include "tdes/eval/evaluate.h"

namespace tdes {
namespace {

TEST(PegInsertLong, ScriptedExpertInsertsIn100EpisodesAndZeroPolicyDoesNot) {
  const TaskEntry& task = FindTask("peg_insert");
  SharedModel model = LoadTaskModel(task);
  const long warnings = MujocoWarningCount();
  EvalOptions options{.episodes = 100, .seed = 2024, .threads = 2};
  const EvalResult scripted = Evaluate(task, model, ScriptedPolicy(), options);
  EXPECT_GE(scripted.success_rate, 0.9);
  EXPECT_EQ(scripted.unstable_resets, 0);
  options.episodes = 32;
  const EvalResult zero = Evaluate(task, model, ZeroPolicy(), options);
  EXPECT_LE(zero.success_any_rate, 0.05);
  EXPECT_EQ(zero.unstable_resets, 0);
  EXPECT_EQ(MujocoWarningCount(), warnings);
}

}  // namespace
}  // namespace tdes
