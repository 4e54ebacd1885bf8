// The refiner's fitness on a simulated task: each candidate is the checkpoint's policy with its
// actor parameters replaced by the candidate (log-std unused, normalizer frozen), scored on
// episodes_per_candidate episodes with actions a ~ N(mu_theta(s), action_std^2 I). Its fitness
// (es.fitness) is the mean over those episodes of
//   discounted_return: sum_t gamma^t r_t;
//   return:            sum_t r_t;
//   success:           the task's success at the final step, plus a tie-break below one episode's
//                      share, (1/2 + atan(R) / pi) / (2 E) for the mean undiscounted return R over
//                      E episodes: ranks order by success first and by return among equals.
//
// Common random numbers: in generation t, episode e of every candidate starts from the same
// reset draw and uses the same action-noise stream (both keyed by (seed, t, e)), so the
// 2m candidates are ranked on identical conditions and s+ - s- measures the perturbation, not
// the luck of the start state. Different generations see different episodes.
//
// Threading: (pair, episode) items are spread over OpenMP threads, one MjEnv, two policy copies
// (the pair's + and - candidates, built from one pass over its noise) and buffers per thread;
// each item depends only on its key, and fitnesses are averaged in episode order, so results
// are identical for any thread count. An unstable step ends the
// episode with reward 0 for that step (as VecEnv does).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "tdes/env/registry.h"
#include "tdes/es/refiner.h"
#include "tdes/nn/policy.h"

namespace tdes {

enum class FitnessKind { kDiscountedReturn, kReturn, kSuccess };

// "discounted_return" | "return" | "success" (es.fitness); UsageError otherwise
FitnessKind ParseFitnessKind(const std::string& name);

struct PolicyFitnessOptions {
  FitnessKind kind = FitnessKind::kDiscountedReturn;
  int episodes_per_candidate = 1;
  double action_std = 0.01;
  double gamma = 0.99;
  std::uint64_t seed = 0;
  int threads = 0;          // 0 = all OpenMP threads
  bool curriculum = false;  // the task's reward curriculum on (the one the handoff policy ended on)
};

class PolicyFitness : public FitnessFunction {
 public:
  PolicyFitness(const TaskEntry& task, SharedModel model, const Policy& policy,
                PolicyFitnessOptions options);
  ~PolicyFitness() override;

  std::int64_t Evaluate(const Population& population, int begin, int end,
                        std::span<double> fitness) override;
  std::int64_t MaxSteps(int candidates) const override;

  // the fitness of one parameter vector on the episodes of `generation`
  double EvaluateParameters(std::span<const double> params, std::uint64_t generation);

 private:
  struct Worker;
  struct Episode {
    double ret = 0.0;  // discounted by gamma for kDiscountedReturn, else undiscounted
    bool success = false;
    std::int64_t steps = 0;
  };
  // one episode of key (generation, episode) with the worker's current parameters
  Episode RunEpisode(Worker& w, Policy& policy, std::uint64_t generation, int episode) const;
  // a candidate's fitness from its episodes
  double Fitness(std::span<const Episode> episodes) const;

  TaskSpec spec_;
  PolicyFitnessOptions options_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<Episode> episodes_;
};

}  // namespace tdes
