#include "tdes/env/tasks/open_drawer.h"

#include <gtest/gtest.h>

#include "env/env_fixture.h"
#include "tdes/env/registry.h"
#include "tdes/eval/evaluate.h"

namespace tdes {
namespace {

// zero action from the keyframe (no reset noise): the servos hold the arm and the drawer's
// spring keeps it shut
TEST(OpenDrawer, ZeroActionHoldsPoseAndDrawerStaysShut) {
  const long warnings_before = MujocoWarningCount();
  const TaskEntry& task = FindTask("open_drawer");
  SharedModel model = LoadTaskModel(task);
  std::unique_ptr<MjEnv> env = task.make(model);
  env->Seed(1);
  env->Reset();
  const mjModel* m = env->model();
  mjData* d = env->mutable_data();
  mj_resetDataKeyframe(m, d, RequireId(m, mjOBJ_KEY, "home"));
  mj_forward(m, d);
  const int tcp = RequireId(m, mjOBJ_SITE, "tcp");
  const int drawer = m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "drawer_joint")];
  double start[3];
  mju_copy3(start, d->site_xpos + 3 * tcp);

  const std::vector<double> zero(env->spec().action_dim, 0.0);
  const int steps = static_cast<int>(2.0 / env->spec().control_dt());
  double max_drift = 0.0, max_opening = 0.0;
  for (int t = 0; t < steps; ++t) {
    const StepOutcome out = env->Step(zero);
    ASSERT_FALSE(out.unstable) << "step " << t;
    max_drift = std::max(max_drift, mju_dist3(start, d->site_xpos + 3 * tcp));
    max_opening = std::max(max_opening, std::abs(d->qpos[drawer]));
  }
  EXPECT_LT(max_drift, 0.005);
  EXPECT_LT(max_opening, 0.001);
  for (int w = 0; w < mjNWARNING; ++w) EXPECT_EQ(d->warning[w].number, 0) << "warning " << w;
  EXPECT_EQ(MujocoWarningCount(), warnings_before);
}

// the privileged expert grasps the handle and pulls the drawer past 0.30 m, and holds it there
// until the final step
TEST(OpenDrawer, ScriptedPolicySolvesTheTask) {
  const long warnings_before = MujocoWarningCount();
  const TaskEntry& task = FindTask("open_drawer");
  const EvalOptions options{.episodes = 100, .seed = 42, .threads = 2};
  const EvalResult r = Evaluate(task, LoadTaskModel(task), ScriptedPolicy(), options);
  EXPECT_GE(r.success_rate, 0.9);
  EXPECT_GE(r.success_any_rate, r.success_rate);
  EXPECT_EQ(r.unstable_resets, 0);
  EXPECT_EQ(MujocoWarningCount(), warnings_before);
}

// doing nothing never opens the drawer
TEST(OpenDrawer, ZeroPolicyFails) {
  const TaskEntry& task = FindTask("open_drawer");
  const EvalOptions options{.episodes = 8, .seed = 43, .threads = 2};
  const EvalResult r = Evaluate(task, LoadTaskModel(task), ZeroPolicy(), options);
  EXPECT_EQ(r.success_any_rate, 0.0);
  EXPECT_EQ(r.unstable_resets, 0);
}

}  // namespace
}  // namespace tdes
