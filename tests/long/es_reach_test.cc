// ES on a simulated task, long enough to show learning (label long, outside the default suite).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "tdes/core/rng.h"
#include "tdes/env/registry.h"
#include "tdes/es/policy_fitness.h"
#include "tdes/es/refiner.h"

namespace tdes {
namespace {

Policy SmallReachPolicy(std::uint64_t seed) {
  const TaskSpec& spec = FindTask("reach").spec;
  Policy p(spec.obs_dim, spec.action_dim, {16}, Activation::kElu, 1.0, false, 10.0);
  Rng rng(seed);
  p.actor().Init(rng);
  return p;
}

std::vector<double> Params(const Policy& p) {
  return {p.parameters().data(), p.parameters().data() + p.num_parameters()};
}

// TD-ES lifts a random (untrained) reach policy's discounted return on held-out episodes
TEST(EsLong, RefinerImprovesAnUntrainedReachPolicy) {
  const TaskEntry& task = FindTask("reach");
  const SharedModel model = LoadTaskModel(task);
  const Policy policy = SmallReachPolicy(5);
  PolicyFitness fitness(task, model, policy,
                        {.episodes_per_candidate = 2, .action_std = 0.01, .seed = 11, .threads = 0});
  RefinerOptions o;
  o.seed = 11;
  o.pairs = 8;
  o.sigma = 0.1;
  o.sigma_decay = 1.0;
  o.sigma_min = 0.1;
  o.optimizer.kind = EsOptimizerKind::kAdam;
  o.optimizer.learning_rate = 0.03;
  Refiner refiner(o, Params(policy), fitness);
  // held-out episodes: generations far beyond the ones the refiner sees
  auto held_out = [&](std::span<const double> theta) {
    double s = 0.0;
    for (std::uint64_t g = 1000; g < 1004; ++g) s += fitness.EvaluateParameters(theta, g);
    return s / 4;
  };
  const double before = held_out(refiner.theta());
  for (int t = 0; t < 15; ++t) refiner.Step();
  const double after = held_out(refiner.theta());
  std::printf("held-out discounted return %.4f -> %.4f\n", before, after);
  EXPECT_GT(after, before + 0.1 * std::fabs(before));
}

}  // namespace
}  // namespace tdes
