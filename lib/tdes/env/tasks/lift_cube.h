// lift_cube: grasp a cube from the table and carry it to a random target (Isaac Lab's
// Isaac-Lift-Cube-Franka-v0; see docs/tasks.md for the differences).
#pragma once

#include <memory>

#include "tdes/env/mj_env.h"

namespace tdes {

TaskSpec LiftCubeSpec();
std::unique_ptr<MjEnv> MakeLiftCube(SharedModel model);
// the same task with the target minus the cube position appended to the observation (39 terms)
TaskSpec LiftCubeRelSpec();
std::unique_ptr<MjEnv> MakeLiftCubeRel(SharedModel model);

}  // namespace tdes
