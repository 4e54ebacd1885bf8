#include "tdes/es/estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "es/analytic_fitness.h"
#include "tdes/core/error.h"
#include "tdes/es/optimizer.h"

namespace tdes {
namespace {

using testing::NegRosenbrock;
using testing::NegRosenbrockGradient;
using testing::Quadratic;
using testing::QuadraticGradient;

// g for m pairs at theta: raw fitness differences or centered ranks
std::vector<double> Estimate(const PerturbationLaw& law, std::span<const double> theta,
                             double (*f)(std::span<const double>), int m, double sigma, bool ranks,
                             std::uint64_t generation = 0, int threads = 0) {
  const NoiseGenerator noise(5, law);
  std::vector<double> fit(2 * m), x(theta.size());
  for (int c = 0; c < 2 * m; ++c) {
    noise.Candidate(generation, c / 2, c % 2 == 0 ? 1.0 : -1.0, sigma, theta, x);
    fit[c] = f(x);
  }
  std::vector<double> scores(2 * m), w(m), g(theta.size());
  if (ranks) {
    CenteredRanks(fit, scores);
  } else {
    scores = fit;
  }
  PairWeights(scores, w);
  EstimateGradient(noise, generation, w, sigma, g, threads);
  return g;
}

double Dot(std::span<const double> a, std::span<const double> b) {
  return std::inner_product(a.begin(), a.end(), b.begin(), 0.0);
}

TEST(CenteredRanks, MeanZeroUnitVarianceTiesShareTheirRank) {
  const std::vector<double> f = {3.0, -1.0, 7.0, 3.0, 0.5, 10.0};
  std::vector<double> s(f.size());
  CenteredRanks(f, s);
  double mean = 0.0, var = 0.0;
  for (double v : s) mean += v;
  mean /= s.size();
  for (double v : s) var += (v - mean) * (v - mean);
  var /= s.size();
  EXPECT_NEAR(mean, 0.0, 1e-15);
  EXPECT_NEAR(var, 1.0, 1e-14);
  EXPECT_EQ(s[0], s[3]);  // the tie
  EXPECT_LT(s[1], s[4]);
  EXPECT_LT(s[4], s[0]);
  EXPECT_LT(s[0], s[2]);
  EXPECT_LT(s[2], s[5]);
  // -1 is worst, 10 best: symmetric around 0
  EXPECT_DOUBLE_EQ(s[1], -s[5]);
}

TEST(CenteredRanks, InvariantToMonotoneTransforms) {
  std::vector<double> f(41);
  for (std::size_t i = 0; i < f.size(); ++i) f[i] = std::sin(1.7 * i) * 5.0;
  f[7] = f[3];
  std::vector<double> a(f.size()), b(f.size()), c(f.size()), t(f.size());
  CenteredRanks(f, a);
  for (std::size_t i = 0; i < f.size(); ++i) t[i] = std::exp(f[i]) * 3.0 + 1.0;
  CenteredRanks(t, b);
  for (std::size_t i = 0; i < f.size(); ++i) t[i] = f[i] * f[i] * f[i] - 100.0;
  CenteredRanks(t, c);
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(a[i], b[i]);
    EXPECT_EQ(a[i], c[i]);
  }
  // a decreasing transform flips every score
  for (std::size_t i = 0; i < f.size(); ++i) t[i] = -f[i];
  CenteredRanks(t, b);
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(a[i], -b[i], 1e-15);
}

TEST(CenteredRanks, AllTiedGivesNoSignalAndNonFiniteIsWorst) {
  std::vector<double> f(6, 2.0), s(6);
  CenteredRanks(f, s);
  for (double v : s) EXPECT_EQ(v, 0.0);
  const std::vector<double> g = {1.0, std::nan(""), 2.0, -HUGE_VAL};
  std::vector<double> r(4);
  CenteredRanks(g, r);
  EXPECT_EQ(r[1], r[3]);
  EXPECT_LT(r[1], r[0]);
}

// raw returns on a quadratic: the antithetic difference is exactly 2 sigma grad.u, so
// E[g] = 2 Var(u) grad J for every law
TEST(Estimator, RawReturnScaleIsTwiceTheVariance) {
  std::vector<double> theta(16);
  for (std::size_t j = 0; j < theta.size(); ++j) theta[j] = 0.3 * std::cos(j);
  const auto grad = QuadraticGradient(theta);
  for (const auto& name : PerturbationLaw::Names()) {
    const PerturbationLaw law = PerturbationLaw::FromName(name);
    const auto g = Estimate(law, theta, Quadratic, 20000, 0.05, false);
    const double scale = Dot(g, grad) / Dot(grad, grad);
    EXPECT_NEAR(scale / (2.0 * law.Variance()), 1.0, 0.03) << name;
    EXPECT_GT(Cosine(g, grad), 0.99) << name;
  }
}

TEST(Estimator, CenteredRanksPointAlongTheTrueGradient) {
  std::vector<double> theta(16);
  for (std::size_t j = 0; j < theta.size(); ++j) theta[j] = 0.3 * std::cos(j);
  for (const char* name : {"triangular", "gaussian", "gaussian_matched"}) {
    const auto g = Estimate(PerturbationLaw::FromName(name), theta, Quadratic, 20000, 0.05, true);
    EXPECT_GT(Cosine(g, QuadraticGradient(theta)), 0.99) << name;
  }
}

TEST(Estimator, RosenbrockDirection) {
  std::vector<double> theta = {-0.5, 0.8, 0.3, 1.2, -0.2, 0.6, 0.9, 0.1};
  const auto grad = NegRosenbrockGradient(theta);
  for (bool ranks : {false, true}) {
    const auto g =
        Estimate(PerturbationLaw(LawKind::kTriangular), theta, NegRosenbrock, 20000, 1e-3, ranks);
    EXPECT_GT(Cosine(g, grad), 0.99) << ranks;
  }
  // few pairs give a noisy direction: the test above is not trivially satisfied
  const auto g =
      Estimate(PerturbationLaw(LawKind::kTriangular), theta, NegRosenbrock, 2, 1e-3, false);
  EXPECT_LT(Cosine(g, grad), 0.99);
}

TEST(Estimator, IdenticalForAnyThreadCount) {
  std::vector<double> theta(5000);
  for (std::size_t j = 0; j < theta.size(); ++j) theta[j] = 0.001 * j;
  const PerturbationLaw law(LawKind::kTriangular);
  const auto a = Estimate(law, theta, Quadratic, 16, 0.01, true, 3, 1);
  const auto b = Estimate(law, theta, Quadratic, 16, 0.01, true, 3, 2);
  const auto c = Estimate(law, theta, Quadratic, 16, 0.01, true, 3, 5);
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
}

TEST(Optimizer, SgdAndAdamAscend) {
  std::vector<double> theta = {1.0, -2.0}, g = {0.5, -0.25}, up(2);
  EsOptimizer sgd({.kind = EsOptimizerKind::kSgd, .learning_rate = 0.1, .weight_decay = 0.5}, 2);
  sgd.Step(theta, g, up);
  EXPECT_DOUBLE_EQ(up[0], 0.1 * (0.5 - 0.5 * 1.0));
  EXPECT_DOUBLE_EQ(theta[1], -2.0 + 0.1 * (-0.25 + 0.5 * 2.0));
  // Adam's first step is lr * sign(g) (up to eps)
  std::vector<double> t2 = {0.0, 0.0};
  EsOptimizer adam({.kind = EsOptimizerKind::kAdam, .learning_rate = 0.01}, 2);
  adam.Step(t2, g, up);
  EXPECT_NEAR(t2[0], 0.01, 1e-9);
  EXPECT_NEAR(t2[1], -0.01, 1e-9);
  EXPECT_EQ(adam.state().t, 1);
  EXPECT_THROW(ParseEsOptimizer("rmsprop"), UsageError);
}

}  // namespace
}  // namespace tdes
