// Evaluate with diagnostics over every registered task: each reports named, finite quantities,
// the same ones every step, and the summary is internally consistent.
#include "tdes/eval/evaluate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "tdes/env/registry.h"

namespace tdes {
namespace {

TEST(EvaluateDiagnostics, EveryTaskReportsConsistentSummaries) {
  for (const TaskEntry& task : Tasks()) {
    SCOPED_TRACE(task.spec.name);
    const EvalOptions options{.episodes = 3, .seed = 7, .threads = 2, .diagnose = true};
    const EvalResult r = Evaluate(task, LoadTaskModel(task), ZeroPolicy(), options);
    ASSERT_FALSE(r.diagnostics.empty());
    std::set<std::string> names;
    for (const DiagnosticSummary& d : r.diagnostics) {
      SCOPED_TRACE(d.name);
      EXPECT_TRUE(names.insert(d.name).second) << "duplicate name";
      for (double v : {d.mean, d.min, d.max, d.final_mean}) EXPECT_TRUE(std::isfinite(v));
      EXPECT_LE(d.min, d.mean);
      EXPECT_LE(d.mean, d.max);
      EXPECT_LE(d.min, d.final_mean);
      EXPECT_LE(d.final_mean, d.max);
    }
    // zero actions hold the pose: the arm stays below Franka's joint speed limits
    const auto speed =
        std::find_if(r.diagnostics.begin(), r.diagnostics.end(),
                     [](const DiagnosticSummary& d) { return d.name == "arm_speed_ratio"; });
    ASSERT_NE(speed, r.diagnostics.end());
    EXPECT_LT(speed->max, 1.0);
  }
}

TEST(EvaluateDiagnostics, TheFinalStepIsTheOneSuccessIsTestedOn) {
  // reach's scripted expert succeeds at every final step: the TCP is then within 2 cm
  const TaskEntry& task = FindTask("reach");
  const EvalOptions options{.episodes = 6, .seed = 3, .threads = 2, .diagnose = true};
  const EvalResult r = Evaluate(task, LoadTaskModel(task), ScriptedPolicy(), options);
  ASSERT_EQ(r.success_rate, 1.0);
  ASSERT_EQ(r.diagnostics[0].name, "tcp_target_distance_m");
  EXPECT_LT(r.diagnostics[0].final_mean, 0.02);
  EXPECT_GT(r.diagnostics[0].max, 0.02);  // the episodes start away from the target
}

TEST(EvaluatePerEpisode, OutcomesByIndexAddUpToTheRates) {
  // episode k is env (k % B)'s (k / B)-th: with B = 3 the first three of six episodes are the
  // three episodes of a 3-episode evaluation, whatever the thread count
  const TaskEntry& task = FindTask("reach");
  const SharedModel model = LoadTaskModel(task);
  const EvalResult six =
      Evaluate(task, model, ZeroPolicy(), {.episodes = 6, .seed = 5, .threads = 2, .max_envs = 3});
  const EvalResult three =
      Evaluate(task, model, ZeroPolicy(), {.episodes = 3, .seed = 5, .threads = 1, .max_envs = 3});
  ASSERT_EQ(six.per_episode.size(), 6u);
  ASSERT_EQ(three.per_episode.size(), 3u);
  double sum = 0.0;
  int successes = 0, successes_any = 0;
  for (const EpisodeOutcome& o : six.per_episode) {
    sum += o.ret;
    successes += o.success;
    successes_any += o.success_any;
  }
  EXPECT_NEAR(sum / 6, six.mean_return, 1e-12);
  EXPECT_EQ(successes / 6.0, six.success_rate);
  EXPECT_EQ(successes_any / 6.0, six.success_any_rate);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(six.per_episode[k].ret, three.per_episode[k].ret) << k;
  EXPECT_NE(six.per_episode[0].ret, six.per_episode[3].ret);  // env 0's second episode differs
}

}  // namespace
}  // namespace tdes
