#include "tdes/es/perturbation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tdes/core/error.h"
#include "tdes/es/noise.h"

namespace tdes {
namespace {

std::vector<PerturbationLaw> AllLaws() {
  std::vector<PerturbationLaw> laws;
  for (const auto& name : PerturbationLaw::Names()) laws.push_back(PerturbationLaw::FromName(name));
  laws.push_back(PerturbationLaw(LawKind::kBeta, {.beta_alpha = 0.7}));
  laws.push_back(PerturbationLaw(LawKind::kBeta, {.beta_alpha = 5.0}));
  laws.push_back(PerturbationLaw(LawKind::kTruncatedGaussian, {.truncated_std = 0.25}));
  laws.push_back(PerturbationLaw(LawKind::kTruncatedGaussian, {.truncated_std = 3.0}));
  return laws;
}

std::vector<double> Draws(const PerturbationLaw& law, int n, std::uint64_t seed = 7) {
  NoiseGenerator noise(seed, law);
  std::vector<double> u(n);
  noise.Fill(3, 5, 0, u);
  return u;
}

// sup |F_n - F| of the sorted sample against the exact CDF
double KolmogorovSmirnov(std::vector<double> x, const PerturbationLaw& law) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = law.Cdf(x[i]);
    d = std::max({d, std::fabs(f - i / n), std::fabs((i + 1) / n - f)});
  }
  return d;
}

TEST(PerturbationLaw, NamesRoundTripAndTdesIsTriangular) {
  for (const auto& name : PerturbationLaw::Names()) {
    EXPECT_EQ(PerturbationLaw::FromName(name).name(), name);
  }
  EXPECT_EQ(PerturbationLaw::FromName("tdes").kind(), LawKind::kTriangular);
  EXPECT_THROW(PerturbationLaw::FromName("cauchy"), UsageError);
  EXPECT_THROW(PerturbationLaw(LawKind::kBeta, {.beta_alpha = 0.0}), UsageError);
  EXPECT_THROW(PerturbationLaw(LawKind::kTruncatedGaussian, {.truncated_std = -1.0}), UsageError);
}

TEST(PerturbationLaw, KnownVariances) {
  EXPECT_DOUBLE_EQ(PerturbationLaw(LawKind::kTriangular).Variance(), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(PerturbationLaw(LawKind::kGaussian).Variance(), 1.0);
  EXPECT_DOUBLE_EQ(PerturbationLaw(LawKind::kGaussianMatched).Variance(), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(PerturbationLaw(LawKind::kUniform).Variance(), 1.0 / 3.0);
  // Beta(1, 1) is the uniform law
  EXPECT_NEAR(PerturbationLaw(LawKind::kBeta, {.beta_alpha = 1.0}).Variance(), 1.0 / 3.0, 1e-15);
  // a very wide truncated normal is nearly uniform, a narrow one nearly N(0, s^2)
  EXPECT_NEAR(PerturbationLaw(LawKind::kTruncatedGaussian, {.truncated_std = 100.0}).Variance(),
              1.0 / 3.0, 1e-4);
  EXPECT_NEAR(PerturbationLaw(LawKind::kTruncatedGaussian, {.truncated_std = 0.1}).Variance(), 0.01,
              1e-12);
}

// density integrates to one, its second moment is Variance() and the CDF is its integral
TEST(PerturbationLaw, DensityCdfAndVarianceAgree) {
  for (const auto& law : AllLaws()) {
    const double lo = law.bounded() ? -1.0 : -12.0, hi = -lo;
    const int n = 200000;
    const double h = (hi - lo) / n;
    double mass = 0.0, second = 0.0;
    for (int i = 0; i < n; ++i) {
      const double u = lo + (i + 0.5) * h;
      const double p = law.Density(u);
      mass += p * h;
      second += u * u * p * h;
      if (i % 5000 == 2500) {
        EXPECT_NEAR(law.Cdf(u + 1e-4) - law.Cdf(u - 1e-4), 2e-4 * p, 1e-9)
            << law.name() << " " << u;
      }
    }
    // beta with a < 1 has integrable spikes at the ends that the midpoint rule undercounts
    const double tol = law.kind() == LawKind::kBeta && law.params().beta_alpha < 1.0 ? 2e-2 : 1e-6;
    EXPECT_NEAR(mass, 1.0, tol) << law.name();
    EXPECT_NEAR(second, law.Variance(), tol) << law.name();
    EXPECT_NEAR(law.Cdf(0.0), 0.5, 1e-12) << law.name();
    EXPECT_NEAR(law.Cdf(lo), 0.0, 1e-12) << law.name();
    EXPECT_NEAR(law.Cdf(hi), 1.0, 1e-12) << law.name();
  }
}

TEST(PerturbationLaw, SamplesHaveTheLawsMomentsAndSupport) {
  const int n = 200000;
  for (const auto& law : AllLaws()) {
    const auto u = Draws(law, n);
    double mean = 0.0, var = 0.0, max_abs = 0.0;
    for (double x : u) {
      mean += x;
      max_abs = std::max(max_abs, std::fabs(x));
    }
    mean /= n;
    for (double x : u) var += (x - mean) * (x - mean);
    var /= n - 1;
    const double sd = std::sqrt(law.Variance());
    EXPECT_NEAR(mean, 0.0, 5.0 * sd / std::sqrt(n)) << law.name();
    // the variance of the sample variance is below 2 sigma^4 / n for these light tails
    EXPECT_NEAR(var, law.Variance(), 5.0 * law.Variance() * std::sqrt(2.0 / n)) << law.name();
    if (law.bounded()) {
      EXPECT_LE(max_abs, 1.0) << law.name();
      EXPECT_GT(max_abs, 0.8) << law.name();
    } else {
      EXPECT_GT(max_abs, 1.5 * sd * 2.0) << law.name();
    }
  }
}

TEST(PerturbationLaw, KolmogorovSmirnovAgainstTheExactCdf) {
  // critical value at the 0.1% level is 1.95 / sqrt(n)
  const int n = 50000;
  const double critical = 1.95 / std::sqrt(static_cast<double>(n));
  for (const auto& law : AllLaws()) {
    EXPECT_LT(KolmogorovSmirnov(Draws(law, n), law), critical) << law.name();
  }
  // the test has power: triangular draws are far from uniform and from the matched gaussian
  const auto tri = Draws(PerturbationLaw(LawKind::kTriangular), n);
  EXPECT_GT(KolmogorovSmirnov(tri, PerturbationLaw(LawKind::kUniform)), 5 * critical);
  EXPECT_GT(KolmogorovSmirnov(tri, PerturbationLaw(LawKind::kGaussianMatched)), critical);
}

TEST(PerturbationLaw, InverseNormalCdfRoundTrips) {
  // NormalCdf(x) near 1 carries only the absolute precision of 1 - p, so stop at x = 5
  for (double x = -8.0; x <= 5.0; x += 0.37) {
    EXPECT_NEAR(InverseNormalCdf(NormalCdf(x)), x, 1e-9 * std::max(1.0, std::fabs(x))) << x;
  }
  EXPECT_NEAR(InverseNormalCdf(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(InverseNormalCdf(1e-10), -6.361340902404056, 1e-12);
}

TEST(PerturbationLaw, IncompleteBetaKnownValues) {
  // I_x(1, 1) = x; I_x(2, 2) = 3x^2 - 2x^3; symmetry I_x(a, b) = 1 - I_{1-x}(b, a)
  for (double x = 0.05; x < 1.0; x += 0.1) {
    EXPECT_NEAR(RegularizedIncompleteBeta(x, 1.0, 1.0), x, 1e-14);
    EXPECT_NEAR(RegularizedIncompleteBeta(x, 2.0, 2.0), 3 * x * x - 2 * x * x * x, 1e-14);
    EXPECT_NEAR(RegularizedIncompleteBeta(x, 2.5, 0.7),
                1.0 - RegularizedIncompleteBeta(1.0 - x, 0.7, 2.5), 1e-13);
  }
}

}  // namespace
}  // namespace tdes
