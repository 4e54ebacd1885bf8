// The ES refiner (the paper's Algorithm 1) over an abstract fitness function.
//
// One generation t:
//   u_i = noise(seed, t, i) for pairs i < m; candidates 2i = theta + sigma u_i,
//   2i+1 = theta - sigma u_i; fitnesses from the FitnessFunction (split over ranks by pairs);
//   scores = centered ranks (or raw fitness); g = 1/(m sigma) sum_i (s_2i - s_2i+1) u_i;
//   theta <- optimizer step (learning rate constant, or scaled by sigma_t / sigma_0);
//   sigma <- max(decay * sigma, sigma_min).
// Budget: every candidate evaluation reports its env steps; a generation starts only if the
// fitness function's upper bound on its cost still fits in step_budget, so refinement never
// spends more than its share.
//
// Determinism: the result depends only on (options, theta0, fitness function), never on the
// thread count or the number of ranks: perturbations are regenerated from counters, fitnesses
// are gathered in candidate order and every rank applies the identical update.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tdes/es/communicator.h"
#include "tdes/es/estimator.h"
#include "tdes/es/noise.h"
#include "tdes/es/optimizer.h"

namespace tdes {

struct RefinerOptions {
  PerturbationLaw law{LawKind::kTriangular};
  std::uint64_t seed = 0;
  int pairs = 32;
  double sigma = 0.0125;
  double sigma_decay = 0.99;
  double sigma_min = 1e-3;
  EsOptimizerOptions optimizer;
  // the step of generation t uses optimizer.learning_rate x sigma_t / sigma
  // (es.learning_rate_schedule)
  bool learning_rate_follows_sigma = false;
  bool centered_ranks = true;     // false: raw fitness (for analysis and tests)
  std::int64_t step_budget = -1;  // env steps refinement may spend; < 0 unlimited
  int threads = 0;                // 0 = all OpenMP threads
};

// UsageError for sigma <= 0, decay outside (0, 1], sigma_min <= 0 or > sigma, pairs < 1.
void ValidateRefinerOptions(const RefinerOptions& options);

// The candidates of one generation. Candidate c is theta + sigma u_{c/2} for even c and
// theta - sigma u_{c/2} for odd c.
struct Population {
  const NoiseGenerator* noise = nullptr;
  std::uint64_t generation = 0;
  std::span<const double> center;
  double sigma = 0.0;
  int pairs = 0;

  int size() const { return 2 * pairs; }
  std::size_t dim() const { return center.size(); }
  void Candidate(int c, std::span<double> out) const {
    noise->Candidate(generation, static_cast<std::uint64_t>(c / 2), c % 2 == 0 ? 1.0 : -1.0, sigma,
                     center, out);
  }
  // candidates 2i and 2i + 1 from one pass over u_i
  void Pair(int i, std::span<double> plus, std::span<double> minus) const {
    noise->Pair(generation, static_cast<std::uint64_t>(i), sigma, center, plus, minus);
  }
};

class FitnessFunction {
 public:
  virtual ~FitnessFunction() = default;
  // Writes the fitness of candidates [begin, end) into fitness (end - begin values) and returns
  // the env steps spent. Must depend only on the candidates and the generation.
  virtual std::int64_t Evaluate(const Population& population, int begin, int end,
                                std::span<double> fitness) = 0;
  // An upper bound on the env steps of evaluating `candidates` candidates.
  virtual std::int64_t MaxSteps(int candidates) const = 0;
};

struct GenerationResult {
  std::int64_t generation = 0;  // index of the generation just run (0-based)
  double sigma = 0.0;           // sigma the candidates used
  double learning_rate = 0.0;
  std::int64_t env_steps = 0;  // spent by this generation
  double mean_fitness = 0.0, max_fitness = 0.0, min_fitness = 0.0;
  double gradient_norm = 0.0, update_norm = 0.0;
  double near_bound_fraction = 0.0;
  double wall_seconds = 0.0;
  std::vector<double> fitness;  // all 2m, in candidate order
};

// What a checkpoint must hold to resume a refiner exactly.
struct RefinerState {
  std::vector<double> theta;
  double sigma = 0.0;
  std::int64_t generation = 0;
  std::int64_t env_steps = 0;
  EsOptimizer::State optimizer;
};

class Refiner {
 public:
  // comm must outlive the refiner; nullptr runs as one process.
  Refiner(RefinerOptions options, std::vector<double> theta, FitnessFunction& fitness,
          Communicator* comm = nullptr);

  // true if the budget allows one more generation
  bool CanStep() const;
  GenerationResult Step();

  const RefinerOptions& options() const { return options_; }
  const NoiseGenerator& noise() const { return noise_; }
  std::span<const double> theta() const { return theta_; }
  double sigma() const { return sigma_; }
  // the step size of the next generation: the base rate, times sigma_t / sigma_0 when it follows
  // sigma
  double learning_rate() const {
    const double base = options_.optimizer.learning_rate;
    return options_.learning_rate_follows_sigma ? base * sigma_ / options_.sigma : base;
  }
  std::int64_t generation() const { return generation_; }
  std::int64_t env_steps() const { return env_steps_; }
  // env steps one generation may cost at most
  std::int64_t max_generation_steps() const { return max_generation_steps_; }

  RefinerState Save() const;
  void Restore(const RefinerState& state);

 private:
  RefinerOptions options_;
  NoiseGenerator noise_;
  std::vector<double> theta_;
  FitnessFunction& fitness_;
  LocalCommunicator local_;
  Communicator* comm_;
  EsOptimizer optimizer_;
  double sigma_;
  std::int64_t generation_ = 0;
  std::int64_t env_steps_ = 0;
  std::int64_t max_generation_steps_ = 0;
  // per-generation work buffers, allocated once
  std::vector<double> fitness_all_, local_fitness_, scores_, weights_, gradient_, update_;
  std::vector<int> counts_;
};

}  // namespace tdes
