// Perturbation laws for ES: the distribution D of each coordinate of a base sample u. The list of
// laws, their method names and supports is kLaws in perturbation.cc: config validation
// (CheckEsMethod), tdes-refine's help and --law-density, and plot.py's Fig. 4 all read it there.
//
// Convention (docs/es.md, the perturbation laws): candidates are theta +- sigma * u,
// so a bounded law (support [-1, 1]) keeps every coordinate within sigma of theta, the paper's
// hard radius. Laws:
//   triangular          u = U - V, U, V ~ Uniform[0, 1); density 1 - |u|, variance 1/6 (TD-ES)
//   gaussian            N(0, 1): the paper's Gaussian-ES ablation at the same sigma
//   gaussian_matched    N(0, 1/6): the triangular's variance with an unbounded shape, which
//                       separates the effect of the bounded shape from that of smaller steps
//   uniform             Uniform[-1, 1), variance 1/3
//   truncated_gaussian  N(0, s^2) conditioned on [-1, 1] (s = truncated_std)
//   beta                2X - 1 with X ~ Beta(a, a) (a = beta_alpha): a = 1 is uniform, large a
//                       concentrates near 0, variance 1 / (2a + 1)
//   raised_cosine       density (1 + cos(pi u)) / 2, variance 1/3 - 2/pi^2
// For raw returns E[g] = 2 Var(u) grad J + O(sigma^2): at equal sigma and step size the
// triangular law moves six times less than the Gaussian one.
//
// Every sampler maps a short sequence of uniform pairs (one per attempt; rejection samplers
// may use several) to one draw, so draws can be regenerated from a counter-based source. The
// ES noise generator has its own faster path for the triangular law (two coordinates per
// Philox block, noise.h); Sample's triangular case is the same law from 53-bit uniforms.
#pragma once

#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tdes/es/philox.h"

namespace tdes {

enum class LawKind {
  kTriangular,
  kGaussian,
  kGaussianMatched,
  kUniform,
  kTruncatedGaussian,
  kBeta,
  kRaisedCosine,
};

// Shape parameters of the laws that have one.
struct LawParams {
  double beta_alpha = 2.0;     // beta: X ~ Beta(a, a), a > 0
  double truncated_std = 0.5;  // truncated_gaussian: std of the normal before truncation, > 0
};

class PerturbationLaw {
 public:
  // Throws UsageError naming the valid laws (or the bad parameter).
  explicit PerturbationLaw(LawKind kind, LawParams params = {});
  // Accepts a law name or an ES method name ("tdes" is the triangular law).
  static PerturbationLaw FromName(std::string_view name, LawParams params = {});
  // the laws' names, and the es.method of each in the same order
  static std::vector<std::string> Names();
  static std::vector<std::string> MethodNames();
  // the es.method a law or method name selects ("triangular" -> "tdes"); nullopt if none
  static std::optional<std::string> MethodOf(std::string_view name);

  LawKind kind() const { return kind_; }
  const LawParams& params() const { return params_; }
  std::string name() const;
  std::string method() const;
  // true for laws with support [-1, 1]
  bool bounded() const;

  double Variance() const { return variance_; }
  double Density(double u) const;
  double Cdf(double u) const;

  // One draw; draw(k) returns the k-th uniform pair of this coordinate's stream.
  template <class Draw>
  double Sample(Draw&& draw) const;

 private:
  LawKind kind_;
  LawParams params_;
  double variance_ = 0.0;
  // cached constants: truncated gaussian (Phi(-1/s), Z) and beta (log normalizer)
  double tg_lo_ = 0.0, tg_mass_ = 1.0, beta_log_norm_ = 0.0;
};

// Phi^{-1}(p) for p in (0, 1), Wichura's AS241 (relative error about 1e-16).
double InverseNormalCdf(double p);
double NormalCdf(double x);
// the regularized incomplete beta function I_x(a, b)
double RegularizedIncompleteBeta(double x, double a, double b);

// ---- samplers (inline: they sit in the noise generator's inner loop) ----

template <class Draw>
double PerturbationLaw::Sample(Draw&& draw) const {
  switch (kind_) {
    case LawKind::kTriangular: {
      const UniformPair p = draw(0);
      return p.a - p.b;
    }
    case LawKind::kUniform:
      return 2.0 * draw(0).a - 1.0;
    case LawKind::kGaussian:
    case LawKind::kGaussianMatched: {
      // Box-Muller on one pair; 1 - a lies in (0, 1] so the log is finite
      const UniformPair p = draw(0);
      const double z =
          std::sqrt(-2.0 * std::log(1.0 - p.a)) * std::cos(2.0 * std::numbers::pi * p.b);
      return kind_ == LawKind::kGaussian ? z : z * std::sqrt(1.0 / 6.0);
    }
    case LawKind::kTruncatedGaussian: {
      // inverse CDF on the truncated mass; symmetric in p so the tails keep their precision
      const double s = params_.truncated_std;
      const double p = tg_lo_ + draw(0).a * tg_mass_;
      const double u = s * InverseNormalCdf(p);
      return std::fmin(1.0, std::fmax(-1.0, u));
    }
    case LawKind::kBeta: {
      // symmetric beta via Bailey's polar t sampler: T ~ t(2a) and 2X - 1 = T / sqrt(2a + T^2)
      const double nu = 2.0 * params_.beta_alpha;
      for (int k = 0;; ++k) {
        const UniformPair p = draw(k);
        const double x = 2.0 * p.a - 1.0, y = 2.0 * p.b - 1.0;
        const double w = x * x + y * y;
        if (w > 1.0 || w == 0.0) continue;
        // q = T^2 / nu, so u^2 = q / (1 + q)
        const double q = x * x * std::expm1(-(2.0 / nu) * std::log(w)) / w;
        if (q == 0.0) return 0.0;
        return std::copysign(1.0 / std::sqrt(1.0 + 1.0 / q), x);
      }
    }
    case LawKind::kRaisedCosine: {
      // rejection from the uniform envelope, acceptance 1/2
      for (int k = 0;; ++k) {
        const UniformPair p = draw(k);
        const double u = 2.0 * p.a - 1.0;
        if (2.0 * p.b < 1.0 + std::cos(std::numbers::pi * u)) return u;
      }
    }
  }
  return 0.0;
}

}  // namespace tdes
