// The refiner's fitness on a simulated task: each candidate is the checkpoint's policy with its
// actor parameters replaced by the candidate (log-std unused, normalizer frozen), and its
// fitness is the mean discounted return of episodes_per_candidate episodes with actions
// a ~ N(mu_theta(s), action_std^2 I).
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
#include <vector>

#include "tdes/env/registry.h"
#include "tdes/es/refiner.h"
#include "tdes/nn/policy.h"

namespace tdes {

struct PolicyFitnessOptions {
  int episodes_per_candidate = 1;
  double action_std = 0.01;
  double gamma = 0.99;
  std::uint64_t seed = 0;
  int threads = 0;  // 0 = all OpenMP threads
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

  // the mean discounted return of one parameter vector on the episodes of `generation`
  double EvaluateParameters(std::span<const double> params, std::uint64_t generation);

 private:
  struct Worker;
  // one episode of key (generation, episode) with the worker's current parameters
  void RunEpisode(Worker& w, Policy& policy, std::uint64_t generation, int episode, double& ret,
                  std::int64_t& steps) const;

  TaskSpec spec_;
  PolicyFitnessOptions options_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<double> returns_;
  std::vector<std::int64_t> steps_;
};

}  // namespace tdes
