// Fitness shaping and the antithetic ES gradient estimator.
//
//   scores s = CenteredRanks(f) over all 2m fitnesses (candidate 2i is theta + sigma u_i,
//              candidate 2i+1 is theta - sigma u_i)
//   g = 1 / (m sigma) * sum_i (s_{2i} - s_{2i+1}) u_i
// For raw returns (s = f) E[g] = 2 Var(u) grad J + O(sigma^2).
//
// Threading: EstimateGradient splits the coordinates across threads and sums the pairs of each
// coordinate in pair order, so g is bit-identical for any thread count.
#pragma once

#include <cstdint>
#include <span>

#include "tdes/es/noise.h"

namespace tdes {

// Ranks from worst (0) to best (n - 1), ties sharing their average rank, mapped to
// [-0.5, 0.5] and standardized to unit variance (population variance). A non-finite fitness
// ranks below every finite one. If every fitness ties, all scores are 0 (no signal).
void CenteredRanks(std::span<const double> fitness, std::span<double> scores);

// Pair weights w_i = s_{2i} - s_{2i+1} from 2m scores.
void PairWeights(std::span<const double> scores, std::span<double> weights);

struct GradientInfo {
  // fraction of the generation's perturbation coordinates with |u| >= 0.9, i.e. within 10% of
  // the hard radius for bounded laws (for Gaussian laws the same threshold, in units of sigma)
  double near_bound_fraction = 0.0;
};

// g = 1 / (m sigma) * sum_i weights[i] * u_i(generation, pair_offset + i), m = weights.size()
GradientInfo EstimateGradient(const NoiseGenerator& noise, std::uint64_t generation,
                              std::span<const double> weights, double sigma, std::span<double> g,
                              int threads = 0, std::uint64_t pair_offset = 0);

double Norm(std::span<const double> x);
double Cosine(std::span<const double> a, std::span<const double> b);

}  // namespace tdes
