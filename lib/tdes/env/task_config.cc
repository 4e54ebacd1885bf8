#include "tdes/env/task_config.h"

#include <string>
#include <vector>

#include "tdes/core/error.h"
#include "tdes/env/registry.h"

namespace tdes {
void CheckTaskConfig(const Config& c, const ConfigSource& source) {
  if (c.task.empty()) {
    throw UsageError(source.source() +
                     ": task: missing required key (a registered task name, valid: " +
                     JoinedNames(TaskNames()) + ")");
  }
  const TaskEntry* task = nullptr;
  try {
    task = &FindTask(c.task);
  } catch (const UsageError& e) {
    source.Fail("task", e.what());
  }
  const TaskSpec& spec = task->spec;
  if (c.env.curriculum_env_steps > 0 && spec.curriculum.empty()) {
    std::vector<std::string> with;
    for (const TaskEntry& t : Tasks()) {
      if (!t.spec.curriculum.empty()) with.push_back(t.spec.name);
    }
    source.Fail("env.curriculum_env_steps",
                "expected 0: task '" + c.task + "' has no reward curriculum (tasks with one: " +
                    JoinedNames(with) + "), got " + std::to_string(c.env.curriculum_env_steps));
  }
  const auto check_per_dimension = [&](const std::vector<double>& v, const std::string& path) {
    if (v.size() > 1 && v.size() != static_cast<std::size_t>(spec.action_dim)) {
      source.Fail(path, "expected one value or " + std::to_string(spec.action_dim) + " (" + c.task +
                            "'s action dimension), got " + std::to_string(v.size()));
    }
  };
  check_per_dimension(c.ppo.init_std, "ppo.init_std");
  check_per_dimension(c.ppo.noise_correlation, "ppo.noise_correlation");
}

}  // namespace tdes
