// reach: the reference task, deliberately simple and fully commented (see README, "Adding a task").
#pragma once

#include <memory>

#include "tdes/env/mj_env.h"

namespace tdes {

TaskSpec ReachSpec();
std::unique_ptr<MjEnv> MakeReach(SharedModel model);

}  // namespace tdes
