// open_drawer: grasp the handle of a cabinet's top drawer and pull it open (Isaac Lab's
// Isaac-Open-Drawer-Franka-v0; see docs/tasks.md for the differences).
#pragma once

#include <memory>

#include "tdes/env/mj_env.h"

namespace tdes {

TaskSpec OpenDrawerSpec();
std::unique_ptr<MjEnv> MakeOpenDrawer(SharedModel model);

}  // namespace tdes
