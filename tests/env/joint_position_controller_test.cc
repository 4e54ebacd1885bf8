// JointPositionController's joint velocity limit: a far joint target drives the servos well past
// Franka's velocity limits without it, and within them with it (lift_cube's scene and gains).
#include "tdes/env/joint_position_controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tdes/core/mujoco.h"
#include "tdes/env/panda.h"
#include "tdes/env/registry.h"

namespace tdes {
namespace {

// peak |qdot_j| / v_max_j over all arm joints while the arm chases targets 1.5 rad away (the
// largest offsets lift_cube's policies command), first one way, then back
double PeakVelocityRatio(bool limit) {
  const SharedModel model = LoadTaskModel(FindTask("lift_cube"));
  const mjModel* m = model.get();
  const MjDataPtr data = MakeData(m);
  mjData* d = data.get();
  const int home = RequireId(m, mjOBJ_KEY, "home");
  mj_resetDataKeyframe(m, d, home);
  const PandaIds ids(m);
  JointPositionController control(ids, /*scale=*/0.5, /*has_gripper=*/true, m->opt.timestep);
  if (limit) control.LimitJointVelocity(m);
  const double* home_qpos = m->key_qpos + m->nq * home;
  double peak = 0.0;
  for (const double a : {3.0, -3.0}) {
    std::vector<double> action(8, a);
    action[5] = -a;  // joint 6 starts near its range's middle; any sign would do
    control.SetTargets(d, home_qpos, action);
    for (int k = 0; k < 100; ++k) {
      mj_step1(m, d);
      control.ApplyControl(d);
      mj_step2(m, d);
      peak = std::max(peak, MaxArmSpeedRatio(ids, d));
    }
  }
  return peak;
}

TEST(JointPositionController, VelocityLimitKeepsJointsUnderFrankaLimits) {
  const double unlimited = PeakVelocityRatio(false);
  const double limited = PeakVelocityRatio(true);
  EXPECT_GT(unlimited, 1.5) << "without the limit the servos swing far past Franka's limits";
  // the servo's own damping and inertia allow a small transient overshoot of the steady state
  EXPECT_LT(limited, 1.05);
  EXPECT_GT(limited, 0.9) << "the limited arm still moves at about its top speed";
}

}  // namespace
}  // namespace tdes
