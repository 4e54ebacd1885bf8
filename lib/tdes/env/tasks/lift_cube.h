// lift_cube: grasp a cube from the table and carry it to a random target (Isaac Lab's
// Isaac-Lift-Cube-Franka-v0; see docs/tasks.md for the differences).
#pragma once

#include <memory>

#include "tdes/env/mj_env.h"

namespace tdes {

TaskSpec LiftCubeSpec();
std::unique_ptr<MjEnv> MakeLiftCube(SharedModel model);

}  // namespace tdes
