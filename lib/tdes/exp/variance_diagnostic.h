// tdes-refine --diagnose-variance: how much the ES gradient estimate varies under each
// perturbation law at one checkpoint (docs/stats.md, "The variance diagnostic").
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "tdes/core/checkpoint.h"
#include "tdes/core/config.h"

namespace tdes {

// K independent gradient estimates per law at the checkpoint's parameters (estimate k of every
// law uses the episodes of generation k); the JSON of docs/stats.md ("The variance diagnostic").
nlohmann::json DiagnoseVariance(const Config& config, const Checkpoint& ckpt,
                                const std::string& checkpoint_name, int estimates);

}  // namespace tdes
