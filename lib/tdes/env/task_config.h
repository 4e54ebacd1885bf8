// The config checks that need the task registry: core reads a config without knowing any task,
// and every caller that loads one passes CheckTaskConfig as its ConfigCheck.
#pragma once

#include "tdes/core/config.h"

namespace tdes {

// Fails (ConfigSource::Fail, naming the key's line) when task is missing or not registered, when
// env.curriculum_env_steps is set for a task without a reward curriculum, or when a per-dimension
// list (ppo.init_std, ppo.noise_correlation) does not match the task's action dimension.
void CheckTaskConfig(const Config& c, const ConfigSource& source);

}  // namespace tdes
