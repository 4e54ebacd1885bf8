#include "tdes/env/joint_position_controller.h"

namespace tdes {

void JointPositionController::SetTargets(mjData* d, const double* home_qpos,
                                         std::span<const double> action) const {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    d->ctrl[ids_.arm_actuator[j]] = home_qpos[ids_.qpos[j]] + scale_ * action[j];
  }
  if (has_gripper_) {
    d->ctrl[ids_.gripper_actuator] = action[PandaIds::kArmJoints] < 0.0 ? 0.0 : kGripperOpen;
  } else {
    d->ctrl[ids_.gripper_actuator] = kGripperOpen;
  }
}

void JointPositionController::ApplyControl(mjData* d) const {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    d->qfrc_applied[ids_.dof[j]] = d->qfrc_bias[ids_.dof[j]];
  }
}

void JointPositionController::ActionForJoints(const double* home_qpos, std::span<const double> q,
                                              std::span<double> action) const {
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    action[j] = (q[j] - home_qpos[ids_.qpos[j]]) / scale_;
  }
}

}  // namespace tdes
