// Analytic ES objectives for tests: fitness without simulation, with a known gradient.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "tdes/es/refiner.h"

namespace tdes::testing {

// f(theta) = -0.5 * sum_j a_j (theta_j - c_j)^2 with a_j = 1 + j % 5
inline double Quadratic(std::span<const double> x) {
  double f = 0.0;
  for (std::size_t j = 0; j < x.size(); ++j) {
    const double d = x[j] - 0.1 * static_cast<double>(j % 7);
    f -= 0.5 * (1.0 + static_cast<double>(j % 5)) * d * d;
  }
  return f;
}

inline std::vector<double> QuadraticGradient(std::span<const double> x) {
  std::vector<double> g(x.size());
  for (std::size_t j = 0; j < x.size(); ++j) {
    g[j] = -(1.0 + static_cast<double>(j % 5)) * (x[j] - 0.1 * static_cast<double>(j % 7));
  }
  return g;
}

// the negated Rosenbrock function (ES maximizes)
inline double NegRosenbrock(std::span<const double> x) {
  double f = 0.0;
  for (std::size_t j = 0; j + 1 < x.size(); ++j) {
    f -= 100.0 * std::pow(x[j + 1] - x[j] * x[j], 2) + std::pow(1.0 - x[j], 2);
  }
  return f;
}

inline std::vector<double> NegRosenbrockGradient(std::span<const double> x) {
  std::vector<double> g(x.size(), 0.0);
  for (std::size_t j = 0; j + 1 < x.size(); ++j) {
    const double r = x[j + 1] - x[j] * x[j];
    g[j] -= -400.0 * x[j] * r - 2.0 * (1.0 - x[j]);
    g[j + 1] -= 200.0 * r;
  }
  return g;
}

// Fitness = objective(candidate); each candidate costs steps_per_candidate "env steps".
class AnalyticFitness : public FitnessFunction {
 public:
  explicit AnalyticFitness(std::function<double(std::span<const double>)> objective,
                           std::int64_t steps_per_candidate = 1)
      : objective_(std::move(objective)), steps_(steps_per_candidate) {}

  std::int64_t Evaluate(const Population& pop, int begin, int end,
                        std::span<double> fitness) override {
    std::vector<double> x(pop.dim());
    for (int c = begin; c < end; ++c) {
      pop.Candidate(c, x);
      fitness[c - begin] = objective_(x);
    }
    calls_ += end - begin;
    return steps_ * (end - begin);
  }
  std::int64_t MaxSteps(int candidates) const override { return steps_ * candidates; }
  std::int64_t calls() const { return calls_; }

 private:
  std::function<double(std::span<const double>)> objective_;
  std::int64_t steps_;
  std::int64_t calls_ = 0;
};

}  // namespace tdes::testing
