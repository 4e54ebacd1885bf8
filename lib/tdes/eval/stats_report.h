// The stats report (eval/stats.h) rendered as the JSON and Markdown files tdes-eval stats writes.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "tdes/eval/stats.h"

namespace tdes {

// JSON with the keys docs/stats.md lists (per_task, aggregate, probability_of_improvement,
// performance_profile, reps, seed, confidence) plus profile_reps, baseline, tasks, methods.
nlohmann::ordered_json ToJson(const StatsReport& report);

// The paper's tables: per-task mean +- std (Table 2 in the issues' numbering), aggregate IQM and
// mean with CIs and P(improvement) (Table 3), then median, optimality gap and all computed pairs.
std::string ToMarkdown(const StatsReport& report);

}  // namespace tdes
