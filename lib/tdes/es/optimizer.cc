#include "tdes/es/optimizer.h"

#include <cmath>

#include "tdes/core/error.h"

namespace tdes {

EsOptimizerKind ParseEsOptimizer(std::string_view name) {
  if (name == "sgd") return EsOptimizerKind::kSgd;
  if (name == "adam") return EsOptimizerKind::kAdam;
  throw UsageError("unknown ES optimizer '" + std::string(name) + "' (valid: sgd, adam)");
}

std::string EsOptimizerName(EsOptimizerKind kind) {
  return kind == EsOptimizerKind::kAdam ? "adam" : "sgd";
}

EsOptimizer::EsOptimizer(EsOptimizerOptions options, std::size_t dim)
    : options_(options), dim_(dim) {
  if (!(options_.learning_rate > 0.0)) throw UsageError("ES learning_rate must be positive");
  if (!(options_.weight_decay >= 0.0)) throw UsageError("ES weight_decay must be >= 0");
  if (options_.kind == EsOptimizerKind::kAdam) {
    state_.m.assign(dim_, 0.0);
    state_.v.assign(dim_, 0.0);
  }
}

void EsOptimizer::Step(std::span<double> theta, std::span<const double> g,
                       std::span<double> update) {
  if (theta.size() != dim_ || g.size() != dim_ || update.size() != dim_) {
    throw UsageError("EsOptimizer::Step: expected vectors of size " + std::to_string(dim_));
  }
  const double lr = options_.learning_rate;
  const double wd = options_.weight_decay;
  if (options_.kind == EsOptimizerKind::kSgd) {
    for (std::size_t j = 0; j < dim_; ++j) {
      update[j] = lr * (g[j] - wd * theta[j]);
      theta[j] += update[j];
    }
    return;
  }
  ++state_.t;
  const double b1 = options_.beta1, b2 = options_.beta2;
  const double c1 = 1.0 - std::pow(b1, static_cast<double>(state_.t));
  const double c2 = 1.0 - std::pow(b2, static_cast<double>(state_.t));
  for (std::size_t j = 0; j < dim_; ++j) {
    const double gj = g[j] - wd * theta[j];
    state_.m[j] = b1 * state_.m[j] + (1.0 - b1) * gj;
    state_.v[j] = b2 * state_.v[j] + (1.0 - b2) * gj * gj;
    update[j] = lr * (state_.m[j] / c1) / (std::sqrt(state_.v[j] / c2) + options_.epsilon);
    theta[j] += update[j];
  }
}

void EsOptimizer::Restore(State state) {
  const std::size_t want = options_.kind == EsOptimizerKind::kAdam ? dim_ : 0;
  if (state.m.size() != want || state.v.size() != want || state.t < 0) {
    throw UsageError("ES optimizer state does not match: expected " + std::to_string(want) +
                     " moments for " + EsOptimizerName(options_.kind));
  }
  state_ = std::move(state);
}

}  // namespace tdes
