// The ES parameter update: theta <- theta + step(g), ascent on the estimated gradient.
//
//   sgd:  theta += alpha * (g - weight_decay * theta)
//   adam: Adam (Kingma and Ba) on g' = g - weight_decay * theta, as in Salimans et al.'s code
//         (an L2 term on the ascent direction; betas 0.9 / 0.999, eps 1e-8 by default).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace tdes {

enum class EsOptimizerKind { kSgd, kAdam };

struct EsOptimizerOptions {
  EsOptimizerKind kind = EsOptimizerKind::kSgd;
  double learning_rate = 0.005;
  double weight_decay = 0.0;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

// "sgd" or "adam"; UsageError otherwise.
EsOptimizerKind ParseEsOptimizer(std::string_view name);
std::string EsOptimizerName(EsOptimizerKind kind);

class EsOptimizer {
 public:
  struct State {
    std::vector<double> m, v;  // empty for sgd
    std::int64_t t = 0;
  };

  EsOptimizer(EsOptimizerOptions options, std::size_t dim);

  // Applies one ascent step to theta from g; writes the applied change into update.
  void Step(std::span<double> theta, std::span<const double> g, std::span<double> update);

  const EsOptimizerOptions& options() const { return options_; }
  // the rate of the next steps (the refiner's sigma-following schedule)
  void set_learning_rate(double lr) { options_.learning_rate = lr; }
  const State& state() const { return state_; }
  // UsageError when the sizes do not match this optimizer
  void Restore(State state);

 private:
  EsOptimizerOptions options_;
  std::size_t dim_;
  State state_;
};

}  // namespace tdes
