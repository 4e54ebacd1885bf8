#include "tdes/es/estimator.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "tdes/core/error.h"

namespace tdes {
namespace {

// coordinates per task: large enough to amortize the loop over pairs, small enough to balance
constexpr std::size_t kChunk = 2048;

}  // namespace

void CenteredRanks(std::span<const double> fitness, std::span<double> scores) {
  const std::size_t n = fitness.size();
  if (scores.size() != n) throw UsageError("CenteredRanks: scores must match fitness size");
  if (n == 0) return;
  // non-finite values sort first (worst); ties in index order keep the sort deterministic
  auto key = [&](std::size_t i) { return std::isfinite(fitness[i]) ? fitness[i] : -HUGE_VAL; };
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<double> rank(n);
  for (std::size_t lo = 0; lo < n;) {
    std::size_t hi = lo + 1;
    while (hi < n && key(order[hi]) == key(order[lo])) ++hi;
    const double average = 0.5 * static_cast<double>(lo + hi - 1);
    for (std::size_t k = lo; k < hi; ++k) rank[order[k]] = average;
    lo = hi;
  }
  if (n == 1) {
    scores[0] = 0.0;
    return;
  }
  double mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    scores[i] = rank[i] / static_cast<double>(n - 1) - 0.5;
    mean += scores[i];
  }
  mean /= static_cast<double>(n);
  double var = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    scores[i] -= mean;
    var += scores[i] * scores[i];
  }
  var /= static_cast<double>(n);
  const double scale = var > 0.0 ? 1.0 / std::sqrt(var) : 0.0;
  for (std::size_t i = 0; i < n; ++i) scores[i] *= scale;
}

void PairWeights(std::span<const double> scores, std::span<double> weights) {
  if (scores.size() != 2 * weights.size()) {
    throw UsageError("PairWeights: need 2m scores for m weights");
  }
  for (std::size_t i = 0; i < weights.size(); ++i) weights[i] = scores[2 * i] - scores[2 * i + 1];
}

GradientInfo EstimateGradient(const NoiseGenerator& noise, std::uint64_t generation,
                              std::span<const double> weights, double sigma, std::span<double> g,
                              int threads, std::uint64_t pair_offset) {
  const std::size_t d = g.size();
  const std::size_t m = weights.size();
  if (m == 0) throw UsageError("EstimateGradient: needs at least one pair");
  if (!(sigma > 0.0)) throw UsageError("EstimateGradient: sigma must be positive");
  const double scale = 1.0 / (static_cast<double>(m) * sigma);
  const std::int64_t chunks = static_cast<std::int64_t>((d + kChunk - 1) / kChunk);
  // small problems stay serial: a parallel region costs more than it saves there
  const int nthreads = static_cast<int>(
      std::min<std::int64_t>(threads > 0 ? threads : omp_get_max_threads(), chunks));
  std::int64_t near = 0;
#pragma omp parallel num_threads(nthreads) reduction(+ : near) if (nthreads > 1)
  {
    std::vector<double> u(kChunk);
#pragma omp for schedule(static)
    for (std::int64_t c = 0; c < chunks; ++c) {
      const std::size_t begin = static_cast<std::size_t>(c) * kChunk;
      const std::size_t len = std::min(kChunk, d - begin);
      double* out = g.data() + begin;
      std::fill(out, out + len, 0.0);
      for (std::size_t i = 0; i < m; ++i) {
        noise.Fill(generation, pair_offset + i, begin, {u.data(), len});
        const double w = weights[i];
        for (std::size_t j = 0; j < len; ++j) {
          out[j] += w * u[j];
          near += std::fabs(u[j]) >= 0.9;
        }
      }
      for (std::size_t j = 0; j < len; ++j) out[j] *= scale;
    }
  }
  GradientInfo info;
  info.near_bound_fraction =
      d > 0 ? static_cast<double>(near) / (static_cast<double>(d) * static_cast<double>(m)) : 0.0;
  return info;
}

double Norm(std::span<const double> x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return std::sqrt(s);
}

double Cosine(std::span<const double> a, std::span<const double> b) {
  if (a.size() != b.size()) throw UsageError("Cosine: size mismatch");
  double ab = 0.0, aa = 0.0, bb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += a[i] * b[i];
    aa += a[i] * a[i];
    bb += b[i] * b[i];
  }
  return aa > 0.0 && bb > 0.0 ? ab / std::sqrt(aa * bb) : 0.0;
}

}  // namespace tdes
