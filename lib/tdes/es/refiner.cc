#include "tdes/es/refiner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "tdes/core/error.h"

namespace tdes {

void ValidateRefinerOptions(const RefinerOptions& o) {
  auto num = [](double x) { return std::to_string(x); };
  if (!(o.sigma > 0.0) || !std::isfinite(o.sigma)) {
    throw UsageError("es.sigma must be > 0, got " + num(o.sigma));
  }
  if (!(o.sigma_decay > 0.0 && o.sigma_decay <= 1.0)) {
    throw UsageError("es.sigma_decay must be in (0, 1], got " + num(o.sigma_decay));
  }
  if (!(o.sigma_min > 0.0) || o.sigma_min > o.sigma) {
    throw UsageError("es.sigma_min must be in (0, es.sigma], got " + num(o.sigma_min) +
                     " with es.sigma " + num(o.sigma));
  }
  if (o.pairs < 1) throw UsageError("es.pairs must be >= 1, got " + std::to_string(o.pairs));
}

Refiner::Refiner(RefinerOptions options, std::vector<double> theta, FitnessFunction& fitness,
                 Communicator* comm)
    : options_(options),
      noise_(options.seed, options.law),
      theta_(std::move(theta)),
      fitness_(fitness),
      comm_(comm != nullptr ? comm : &local_),
      optimizer_(options.optimizer, theta_.size()),
      sigma_(options.sigma) {
  ValidateRefinerOptions(options_);
  const int n = 2 * options_.pairs;
  max_generation_steps_ = fitness_.MaxSteps(n);
  fitness_all_.resize(n);
  scores_.resize(n);
  weights_.resize(options_.pairs);
  gradient_.resize(theta_.size());
  update_.resize(theta_.size());
  const int ranks = comm_->size();
  counts_.resize(ranks);
  for (int r = 0; r < ranks; ++r) {
    const Share s = ShareOf(options_.pairs, r, ranks);
    counts_[r] = 2 * (s.end - s.begin);
  }
  local_fitness_.resize(counts_[comm_->rank()]);
}

bool Refiner::CanStep() const {
  return options_.step_budget < 0 || env_steps_ + max_generation_steps_ <= options_.step_budget;
}

GenerationResult Refiner::Step() {
  const auto start = std::chrono::steady_clock::now();
  GenerationResult r;
  r.generation = generation_;
  r.sigma = sigma_;
  r.learning_rate = learning_rate();
  optimizer_.set_learning_rate(r.learning_rate);

  Population pop;
  pop.noise = &noise_;
  pop.generation = static_cast<std::uint64_t>(generation_);
  pop.center = theta_;
  pop.sigma = sigma_;
  pop.pairs = options_.pairs;

  // this rank's pairs, then every rank's fitnesses in candidate order
  const Share share = ShareOf(options_.pairs, comm_->rank(), comm_->size());
  const std::int64_t local_steps =
      local_fitness_.empty()
          ? 0
          : fitness_.Evaluate(pop, 2 * share.begin, 2 * share.end, local_fitness_);
  comm_->AllGather(local_fitness_, counts_, fitness_all_);
  r.env_steps = comm_->AllSum(local_steps);

  if (options_.centered_ranks) {
    CenteredRanks(fitness_all_, scores_);
  } else {
    scores_ = fitness_all_;
  }
  PairWeights(scores_, weights_);
  const GradientInfo info =
      EstimateGradient(noise_, pop.generation, weights_, sigma_, gradient_, options_.threads);
  optimizer_.Step(theta_, gradient_, update_);

  double sum = 0.0;
  r.max_fitness = -HUGE_VAL;
  r.min_fitness = HUGE_VAL;
  for (double f : fitness_all_) {
    sum += f;
    r.max_fitness = std::max(r.max_fitness, f);
    r.min_fitness = std::min(r.min_fitness, f);
  }
  r.mean_fitness = sum / static_cast<double>(fitness_all_.size());
  r.gradient_norm = Norm(gradient_);
  r.update_norm = Norm(update_);
  r.near_bound_fraction = info.near_bound_fraction;
  r.fitness = fitness_all_;

  env_steps_ += r.env_steps;
  ++generation_;
  sigma_ = std::max(options_.sigma_decay * sigma_, options_.sigma_min);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

RefinerState Refiner::Save() const {
  return {theta_, sigma_, generation_, env_steps_, optimizer_.state()};
}

void Refiner::Restore(const RefinerState& state) {
  if (state.theta.size() != theta_.size()) {
    throw UsageError("ES state has " + std::to_string(state.theta.size()) +
                     " parameters, expected " + std::to_string(theta_.size()));
  }
  if (!(state.sigma > 0.0) || state.generation < 0 || state.env_steps < 0) {
    throw UsageError("ES state is invalid (sigma, generation or env steps)");
  }
  optimizer_.Restore(state.optimizer);
  theta_ = state.theta;
  sigma_ = state.sigma;
  generation_ = state.generation;
  env_steps_ = state.env_steps;
}

}  // namespace tdes
