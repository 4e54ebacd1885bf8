#include "tdes/env/joint_position_controller.h"

#include <algorithm>

namespace tdes {

void JointPositionController::SetTargets(mjData* d, const double* home_qpos,
                                         std::span<const double> action) {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    d->ctrl[ids_.arm_actuator[j]] = home_qpos[ids_.qpos[j]] + scale_ * action[j];
  }
  gripper_target_ =
      has_gripper_ && action[PandaIds::kArmJoints] < 0.0 ? 0.0 : kGripperOpen;
  if (gripper_step_ <= 0.0) d->ctrl[ids_.gripper_actuator] = gripper_target_;
}

void JointPositionController::ApplyControl(mjData* d) const {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    d->qfrc_applied[ids_.dof[j]] = d->qfrc_bias[ids_.dof[j]];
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
