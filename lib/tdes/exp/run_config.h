// The check every tool applies to a config it loads: core reads the fields and checks them
// against each other; the layers above check what only they know.
#pragma once

#include "tdes/core/config.h"

namespace tdes {

// CheckTaskConfig (the task and its dimensions, env/task_config.h) then CheckEsMethod (es.method
// names a perturbation law, es/refine_config.h). The ConfigCheck of tdes-train, tdes-refine and
// of a config read back from a checkpoint.
void CheckRunConfig(Config& config, const ConfigSource& source);

}  // namespace tdes
