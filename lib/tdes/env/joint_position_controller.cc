#include "tdes/env/joint_position_controller.h"

#include <algorithm>

#include "tdes/core/error.h"

namespace tdes {

void JointPositionController::LimitJointVelocity(const mjModel* m) {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    const int a = ids_.arm_actuator[j];
    const double kp = m->actuator_gainprm[a * mjNGAIN];
    const double kv = -m->actuator_biasprm[a * mjNBIAS + 2];
    if (!(kp > 0.0) || !(kv > 0.0)) {
      throw RuntimeError("joint velocity limit: arm actuator " + std::to_string(j + 1) +
                         " is not a PD servo (kp and kv must be positive)");
    }
    max_lead_[j] = PandaIds::kMaxJointVelocity[j] * kv / kp;
  }
  limit_velocity_ = true;
}

void JointPositionController::SetTargets(mjData* d, const double* home_qpos,
                                         std::span<const double> action) {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    arm_target_[j] = home_qpos[ids_.qpos[j]] + scale_ * action[j];
    d->ctrl[ids_.arm_actuator[j]] = arm_target_[j];
  }
  gripper_target_ = has_gripper_ && action[PandaIds::kArmJoints] < 0.0 ? 0.0 : kGripperOpen;
  if (gripper_step_ <= 0.0) d->ctrl[ids_.gripper_actuator] = gripper_target_;
}

void JointPositionController::ApplyControl(mjData* d) const {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    d->qfrc_applied[ids_.dof[j]] = d->qfrc_bias[ids_.dof[j]];
  }
  if (limit_velocity_) {
    for (int j = 0; j < PandaIds::kArmJoints; ++j) {
      const double q = d->qpos[ids_.qpos[j]];
      d->ctrl[ids_.arm_actuator[j]] =
          std::clamp(arm_target_[j], q - max_lead_[j], q + max_lead_[j]);
    }
  }
  if (gripper_step_ > 0.0) {
    double& ctrl = d->ctrl[ids_.gripper_actuator];
    ctrl += std::clamp(gripper_target_ - ctrl, -gripper_step_, gripper_step_);
  }
}

void JointPositionController::ActionForJoints(const double* home_qpos, std::span<const double> q,
                                              std::span<double> action) const {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    action[j] = (q[j] - home_qpos[ids_.qpos[j]]) / scale_;
  }
}

}  // namespace tdes
