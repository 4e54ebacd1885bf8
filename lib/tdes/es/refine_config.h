// The ES refiner's settings read from a run config, and the check between a config and the
// checkpoint it refines (tdes-refine's run: exp/refine.h).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tdes/core/checkpoint.h"
#include "tdes/core/config.h"
#include "tdes/es/policy_fitness.h"
#include "tdes/es/refiner.h"

namespace tdes {

// The law parameters of a config (es.beta, es.truncated_std).
LawParams LawParamsFromConfig(const Config& config);
// The refiner settings of a config (law, schedule, optimizer, pairs, threads, seed).
RefinerOptions RefinerOptionsFromConfig(const Config& config);
// The candidate fitness of a config (es.fitness, episodes, action noise, gamma) for refining ckpt,
// whose PPO env steps say which reward PPO ended on (the curriculum).
PolicyFitnessOptions FitnessOptionsFromConfig(const Config& config, const Checkpoint& ckpt);
// UsageError when the checkpoint is for another task or has other network shapes than the
// config's ppo.actor.
void CheckCheckpointMatchesConfig(const Checkpoint& ckpt, const Config& config,
                                  const std::string& source);
// The policy a checkpoint holds, with its observation normalizer frozen (what ES perturbs).
Policy FrozenPolicy(const Checkpoint& ckpt);

// n draws of sigma * u from the config's law (pair 0, generation 0, coordinates 0..n-1).
std::vector<double> SampleNoise(const Config& config, std::int64_t n);

// The exact density of sigma * u under the config's law on `points` evenly spaced x from
// -half_width to half_width (sigma for a bounded law, 4 sigma otherwise): f(x / sigma) / sigma.
// JSON {format: tdes-law-density, law, method, bounded, sigma, x: [...], density: [...]}, what
// plot.py's sampler histograms draw their curves from (tdes-refine --law-density).
nlohmann::json LawDensity(const Config& config, int points);

// The ConfigCheck of es.method: a law's method or name (kLaws in perturbation.cc), read as the
// method it selects ("triangular" -> "tdes"); any other value fails naming the key and the methods.
void CheckEsMethod(Config& config, const ConfigSource& source);

}  // namespace tdes
