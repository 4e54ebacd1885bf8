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

}  // namespace
}  // namespace tdes
