#include "tdes/rl/action_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tdes/core/error.h"

namespace tdes {
namespace {

// rho = 0 is PPO's independent noise: the draws of one normal per env and dimension, in that order
TEST(ActionNoise, ZeroCorrelationIsIndependentNormalDraws) {
  ActionNoise noise(3, 2, {});
  EXPECT_FALSE(noise.correlated());
  Rng a(7), b(7);
  const std::vector<int> steps = {5, 0, 9};
  for (int t = 0; t < 4; ++t) {
    const RowMatrix& e = noise.Next(a, steps);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 2; ++j) EXPECT_EQ(e(i, j), b.Normal());
    }
  }
}

// e_t = rho e_{t-1} + sqrt(1 - rho^2) xi_t, restarted at an episode's first step
TEST(ActionNoise, FollowsTheAr1RecursionAndRestartsAtEpisodeStarts) {
  ActionNoise noise(2, 2, {0.0, 0.8});
  EXPECT_TRUE(noise.correlated());
  Rng a(11), b(11);
  std::vector<int> steps = {0, 0};
  RowMatrix prev = noise.Next(a, steps);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_EQ(prev(i, j), b.Normal());
  }
  steps = {1, 0};  // env 1 starts a new episode
  const RowMatrix& e = noise.Next(a, steps);
  EXPECT_EQ(e(0, 0), b.Normal());
  EXPECT_DOUBLE_EQ(e(0, 1), 0.8 * prev(0, 1) + 0.6 * b.Normal());
  EXPECT_EQ(e(1, 0), b.Normal());
  EXPECT_EQ(e(1, 1), b.Normal());
}

// the marginal stays N(0, 1) (so the actions keep the policy's density) and the correlation k
// steps apart is rho^k: moments over 20000 independent envs at step 10 (standard errors about 0.01)
TEST(ActionNoise, MarginalIsStandardNormalAndCorrelationDecaysAsRhoToTheLag) {
  const int envs = 20000;
  const double rho = 0.9;
  ActionNoise noise(envs, 2, {0.0, rho});
  Rng rng(3);
  std::vector<int> steps(envs, 0);
  const RowMatrix first = noise.Next(rng, steps);
  std::fill(steps.begin(), steps.end(), 1);
  RowMatrix prev;
  for (int t = 1; t < 10; ++t) prev = noise.Next(rng, steps);
  const RowMatrix& last = noise.Next(rng, steps);
  for (int j = 0; j < 2; ++j) {
    const double r = j == 0 ? 0.0 : rho;
    EXPECT_NEAR(last.col(j).mean(), 0.0, 0.05) << "dim " << j;
    EXPECT_NEAR(last.col(j).squaredNorm() / envs, 1.0, 0.05) << "dim " << j;
    EXPECT_NEAR(last.col(j).dot(prev.col(j)) / envs, r, 0.05) << "dim " << j;
    EXPECT_NEAR(last.col(j).dot(first.col(j)) / envs, std::pow(r, 10), 0.05) << "dim " << j;
  }
}

TEST(ActionNoise, RejectsAWrongLengthOrRange) {
  EXPECT_THROW(ActionNoise(2, 3, {0.1, 0.2}), UsageError);
  EXPECT_THROW(ActionNoise(2, 2, {0.1, 1.5}), UsageError);
  EXPECT_THROW(ActionNoise(2, 2, {-0.1}), UsageError);
  EXPECT_TRUE(ActionNoise(2, 2, {0.5}).correlated());
}

}  // namespace
}  // namespace tdes
