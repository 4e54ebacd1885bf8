#include "tdes/exp/run_config.h"

#include "tdes/env/task_config.h"
#include "tdes/es/refine_config.h"

namespace tdes {

void CheckRunConfig(Config& config, const ConfigSource& source) {
  CheckTaskConfig(config, source);
  CheckEsMethod(config, source);
}

}  // namespace tdes
