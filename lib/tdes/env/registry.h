// The task registry: every task tdes knows, by name. Apps print TaskNames() on a typo and tests
// loop over Tasks(), so a new task needs exactly one line in registry.cc.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tdes/env/mj_env.h"

namespace tdes {

struct TaskEntry {
  TaskSpec spec;
  std::function<std::unique_ptr<MjEnv>(SharedModel)> make;
};

const std::vector<TaskEntry>& Tasks();
std::vector<std::string> TaskNames();
// Throws UsageError("unknown task 'x' (valid: ...)").
const TaskEntry& FindTask(std::string_view name);
// Loads the task's scene from AssetDir().
SharedModel LoadTaskModel(const TaskEntry& task);

}  // namespace tdes
