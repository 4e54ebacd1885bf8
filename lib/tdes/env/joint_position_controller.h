// Joint-position control of the Panda (Isaac Lab's JointPositionAction + BinaryJointPositionAction).
//
// arm target_j = home_j + scale * a_j for the 7 arm joints (the servo clamps it to the joint
// range); with a gripper term, a_7 < 0 closes (target 0) and a_7 >= 0 opens (0.04 m per finger).
// Every physics substep adds gravity and Coriolis compensation, qfrc_applied = qfrc_bias on the
// arm's dofs, as the real Franka controller does internally; without it the stiff servos sag by
// millimetres at the TCP (Isaac Lab's 80/4 gains would sag centimetres).
#pragma once

#include <span>

#include "tdes/env/panda.h"

namespace tdes {

class JointPositionController {
 public:
  static constexpr double kGripperOpen = 0.04;

  JointPositionController(const PandaIds& ids, double scale, bool has_gripper)
      : ids_(ids), scale_(scale), has_gripper_(has_gripper) {}

  void SetTargets(mjData* d, const double* home_qpos, std::span<const double> action) const;
  // call between mj_step1 and mj_step2
  void ApplyControl(mjData* d) const;

  // the raw action that holds the arm at a joint configuration q (7 values), for experts
  void ActionForJoints(const double* home_qpos, std::span<const double> q,
                       std::span<double> action) const;

 private:
  const PandaIds& ids_;
  double scale_;
  bool has_gripper_;
};

}  // namespace tdes
