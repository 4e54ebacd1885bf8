#include "tdes/env/panda.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace tdes {

PandaIds::PandaIds(const mjModel* m) {
  static constexpr const char* kJointNames[kJoints] = {"joint1", "joint2",        "joint3",
                                                       "joint4", "joint5",        "joint6",
                                                       "joint7", "finger_joint1", "finger_joint2"};
  for (int i = 0; i < kJoints; ++i) {
    const int j = RequireId(m, mjOBJ_JOINT, kJointNames[i]);
    qpos[i] = m->jnt_qposadr[j];
    dof[i] = m->jnt_dofadr[j];
  }
  for (int i = 0; i < kArmJoints; ++i) {
    arm_actuator[i] = RequireId(m, mjOBJ_ACTUATOR, "act" + std::to_string(i + 1));
  }
  gripper_actuator = RequireId(m, mjOBJ_ACTUATOR, "gripper");
  hand_body = RequireId(m, mjOBJ_BODY, "hand");
  left_finger_body = RequireId(m, mjOBJ_BODY, "left_finger");
  right_finger_body = RequireId(m, mjOBJ_BODY, "right_finger");
  tcp_site = RequireId(m, mjOBJ_SITE, "tcp");
  fingertip_site = RequireId(m, mjOBJ_SITE, "fingertip_centered");
  left_tip_site = RequireId(m, mjOBJ_SITE, "left_tip");
  right_tip_site = RequireId(m, mjOBJ_SITE, "right_tip");
}

void WriteJointPosRel(const PandaIds& ids, const mjData* d, const double* home_qpos,
                      std::span<double> out) {
  for (int i = 0; i < PandaIds::kJoints; ++i) {
    out[i] = d->qpos[ids.qpos[i]] - home_qpos[ids.qpos[i]];
  }
}

void WriteJointVel(const PandaIds& ids, const mjData* d, std::span<double> out) {
  for (int i = 0; i < PandaIds::kJoints; ++i) out[i] = d->qvel[ids.dof[i]];
}

double JointVelL2(const PandaIds& ids, const mjData* d) {
  double sum = 0.0;
  for (int i = 0; i < PandaIds::kJoints; ++i) sum += d->qvel[ids.dof[i]] * d->qvel[ids.dof[i]];
  return sum;
}

double FingerOpening(const PandaIds& ids, const mjData* d) {
  return d->qpos[ids.qpos[7]] + d->qpos[ids.qpos[8]];
}

double MaxArmSpeedRatio(const PandaIds& ids, const mjData* d) {
  double peak = 0.0;
  for (int j = 0; j < PandaIds::kArmJoints; ++j) {
    peak = std::max(peak, std::abs(d->qvel[ids.dof[j]]) / PandaIds::kMaxJointVelocity[j]);
  }
  return peak;
}

double ActionRateL2(std::span<const double> a, std::span<const double> b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return sum;
}

}  // namespace tdes
