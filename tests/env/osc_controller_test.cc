#include "tdes/env/osc_controller.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tdes/core/mujoco.h"
#include "tdes/env/panda.h"

namespace tdes {
namespace {

// Factory's gains with the null-space posture at the home pose: with Factory's q_null (joint 1
// at -1.3 rad) the arm first swings through its null space for seconds, and the uncompensated
// joint damping of that motion pushes the fingertip by millimetres
OscController::Options HomePosture(const mjModel* m) {
  OscController::Options o;
  const double* home = m->key_qpos + m->nq * RequireId(m, mjOBJ_KEY, "home");
  for (int j = 0; j < OscController::kArm; ++j) o.q_null[j] = home[j];
  return o;
}

// the torque-driven Panda alone: gravity on, no task code
class OscControllerTest : public ::testing::Test {
 protected:
  OscControllerTest()
      : model_(LoadModel(AssetDir() / "franka/peg_insert.xml")),
        data_(MakeData(model_.get())),
        ids_(model_.get()),
        osc_(model_.get(), ids_, ids_.fingertip_site, HomePosture(model_.get())) {
    mj_resetDataKeyframe(model_.get(), data_.get(), RequireId(model_.get(), mjOBJ_KEY, "home"));
    // park the scene's peg on the table, out of the arm's way
    const int peg = RequireId(model_.get(), mjOBJ_JOINT, "peg_joint");
    double* peg_qpos = data_->qpos + model_->jnt_qposadr[peg];
    peg_qpos[0] = 0.9;
    peg_qpos[1] = 0.6;
    peg_qpos[2] = 0.004;
    peg_qpos[3] = std::sqrt(0.5);
    peg_qpos[4] = std::sqrt(0.5);  // lying on its side
    mj_forward(model_.get(), data_.get());
    const int site = ids_.fingertip_site;
    mju_copy3(start_pos_, data_->site_xpos + 3 * site);
    mju_mat2Quat(start_quat_, data_->site_xmat + 9 * site);
  }

  // simulates `seconds` toward the target; returns the largest |torque| / limit seen
  double Run(double seconds, const double pos[3], const double quat[4], double* max_z = nullptr) {
    const mjModel* m = model_.get();
    mjData* d = data_.get();
    double worst = 0.0;
    const int steps = static_cast<int>(std::lround(seconds / m->opt.timestep));
    for (int s = 0; s < steps; ++s) {
      mj_step1(m, d);
      osc_.Apply(d, pos, quat);
      for (int j = 0; j < OscController::kArm; ++j) {
        const int a = ids_.arm_actuator[j];
        EXPECT_LE(d->ctrl[a], m->actuator_ctrlrange[2 * a + 1]);
        EXPECT_GE(d->ctrl[a], m->actuator_ctrlrange[2 * a]);
        worst = std::max(worst, std::abs(osc_.torque()[j]) / m->actuator_ctrlrange[2 * a + 1]);
      }
      mj_step2(m, d);
      if (max_z != nullptr) *max_z = std::max(*max_z, d->site_xpos[3 * ids_.fingertip_site + 2]);
    }
    mj_forward(m, d);
    return worst;
  }

  double PositionError(const double target[3]) const {
    return mju_dist3(data_->site_xpos + 3 * ids_.fingertip_site, target);
  }

  SharedModel model_;
  MjDataPtr data_;
  PandaIds ids_;
  OscController osc_;
  double start_pos_[3], start_quat_[4];
};

TEST_F(OscControllerTest, HoldsThePoseAgainstGravity) {
  const double worst = Run(2.0, start_pos_, start_quat_);
  EXPECT_LT(PositionError(start_pos_), 1e-3);
  double quat[4], rot[3];
  mju_mat2Quat(quat, data_->site_xmat + 9 * ids_.fingertip_site);
  QuatErrorAxisAngle(start_quat_, quat, rot);
  EXPECT_LT(mju_norm3(rot), 0.01);
  EXPECT_LT(worst, 1.0);
}

// at a static equilibrium F = 0 (the null-space torque cannot balance a task force), so with
// gravity compensated the residual is what is left of the transient after 3 s
TEST_F(OscControllerTest, StepOfTheTargetConvergesWithoutOvershoot) {
  double target[3];
  mju_copy3(target, start_pos_);
  target[2] += 0.05;  // 5 cm up
  double max_z = -1.0;
  Run(3.0, target, start_quat_, &max_z);
  EXPECT_LT(PositionError(target), 2e-3);
  EXPECT_LT(max_z - target[2], 3e-3) << "overshoot";
  // lateral steps too
  target[0] += 0.03;
  target[1] -= 0.03;
  Run(3.0, target, start_quat_);
  EXPECT_LT(PositionError(target), 2e-3);
}

TEST_F(OscControllerTest, YawStepConverges) {
  double rz[4], target_quat[4];
  const double axis[3] = {0.0, 0.0, 1.0};
  mju_axisAngle2Quat(rz, axis, 0.3);
  mju_mulQuat(target_quat, rz, start_quat_);
  Run(3.0, start_pos_, target_quat);
  double quat[4], rot[3];
  mju_mat2Quat(quat, data_->site_xmat + 9 * ids_.fingertip_site);
  QuatErrorAxisAngle(target_quat, quat, rot);
  EXPECT_LT(mju_norm3(rot), 0.02);
  EXPECT_LT(PositionError(start_pos_), 2e-3);
}

TEST(QuatErrorAxisAngle, TakesTheShortWayForEitherSign) {
  const double axis[3] = {0.0, 1.0, 0.0};
  double q[4] = {1.0, 0.0, 0.0, 0.0}, target[4], rot[3];
  mju_axisAngle2Quat(target, axis, 0.4);
  QuatErrorAxisAngle(target, q, rot);
  EXPECT_NEAR(rot[1], 0.4, 1e-12);
  for (double& c : target) c = -c;  // the same rotation
  QuatErrorAxisAngle(target, q, rot);
  EXPECT_NEAR(rot[1], 0.4, 1e-12);
  EXPECT_NEAR(rot[0], 0.0, 1e-12);
}

}  // namespace
}  // namespace tdes
