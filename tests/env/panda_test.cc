// The tdes Panda against Franka's published facts (docs/tasks.md, the robot model):
// at menagerie's "home" joints the TCP and the gravity torques match the published values.
#include "tdes/env/panda.h"

#include <gtest/gtest.h>

#include "tdes/core/mujoco.h"

namespace tdes {
namespace {

TEST(Panda, KinematicsAndGravityMatchTheReference) {
  const SharedModel model = LoadModel(AssetDir() / "franka" / "panda_servos.xml");
  const PandaIds ids(model.get());
  MjDataPtr data = MakeData(model.get());
  const double home[7] = {0, 0, 0, -1.57079, 0, 1.57079, -0.7853};
  for (int j = 0; j < 7; ++j) data->qpos[ids.qpos[j]] = home[j];
  data->qpos[ids.qpos[7]] = data->qpos[ids.qpos[8]] = 0.04;
  mj_forward(model.get(), data.get());
  // the hand origin sits at (0.5545, 0, 0.6245); the TCP is 0.1034 m below it
  const double* hand = data->xpos + 3 * ids.hand_body;
  EXPECT_NEAR(hand[0], 0.5545, 1e-4);
  EXPECT_NEAR(hand[1], 0.0, 1e-6);
  EXPECT_NEAR(hand[2], 0.6245, 1e-4);
  const double* tcp = data->site_xpos + 3 * ids.tcp_site;
  EXPECT_NEAR(tcp[0], hand[0], 1e-6);
  EXPECT_NEAR(tcp[2], hand[2] - 0.1034, 1e-6);
  // the gripper points straight down: the TCP frame's z axis is -world z
  EXPECT_NEAR(data->site_xmat[9 * ids.tcp_site + 8], -1.0, 1e-6);
  // gravity torques at zero velocity (qfrc_bias), N m
  const double expected[7] = {0.0, -29.36, 0.0, 22.05, 0.67, 2.31, 0.0};
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(data->qfrc_bias[ids.dof[j]], expected[j], 0.01) << j;
}

}  // namespace
}  // namespace tdes
