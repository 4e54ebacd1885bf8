#include "tdes/rl/gae.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tdes {
namespace {

// one env, three steps: hand-computed deltas and advantages
struct Case {
  std::vector<std::uint8_t> terminated, truncated;
};

TEST(Gae, NoEpisodeEndBootstrapsWithLastValue) {
  const double g = 0.9, l = 0.8;
  Vector r(3), v(3), tv = Vector::Zero(3), last(1);
  r << 1.0, 2.0, 3.0;
  v << 0.5, 1.0, 1.5;
  last << 2.0;
  Vector adv, ret;
  ComputeGae(3, 1, r, v, {0, 0, 0}, {0, 0, 0}, tv, last, g, l, adv, ret);
  const double d2 = 3.0 + g * 2.0 - 1.5;
  const double d1 = 2.0 + g * 1.5 - 1.0;
  const double d0 = 1.0 + g * 1.0 - 0.5;
  EXPECT_NEAR(adv[2], d2, 1e-12);
  EXPECT_NEAR(adv[1], d1 + g * l * d2, 1e-12);
  EXPECT_NEAR(adv[0], d0 + g * l * (d1 + g * l * d2), 1e-12);
  EXPECT_NEAR(ret[0], adv[0] + 0.5, 1e-12);
}

TEST(Gae, TerminationStopsWithoutBootstrap) {
  const double g = 0.9, l = 0.8;
  Vector r(3), v(3), tv = Vector::Constant(3, 100.0), last(1);
  r << 1.0, 2.0, 3.0;
  v << 0.5, 1.0, 1.5;
  last << 2.0;
  Vector adv, ret;
  // step 1 ends the episode for real; step 2 is a new episode
  ComputeGae(3, 1, r, v, {0, 1, 0}, {0, 0, 0}, tv, last, g, l, adv, ret);
  const double d2 = 3.0 + g * 2.0 - 1.5;
  const double d1 = 2.0 - 1.0;  // no value after a termination
  const double d0 = 1.0 + g * 1.0 - 0.5;
  EXPECT_NEAR(adv[2], d2, 1e-12);
  EXPECT_NEAR(adv[1], d1, 1e-12);
  EXPECT_NEAR(adv[0], d0 + g * l * d1, 1e-12);
}

TEST(Gae, TimeOutBootstrapsWithFinalObservationValue) {
  const double g = 0.9, l = 0.8;
  Vector r(3), v(3), tv = Vector::Zero(3), last(1);
  r << 1.0, 2.0, 3.0;
  v << 0.5, 1.0, 1.5;
  tv[1] = 4.0;  // V(final observation) of the episode that timed out at step 1
  last << 2.0;
  Vector adv, ret;
  ComputeGae(3, 1, r, v, {0, 0, 0}, {0, 1, 0}, tv, last, g, l, adv, ret);
  const double d2 = 3.0 + g * 2.0 - 1.5;
  const double d1 = 2.0 + g * 4.0 - 1.0;  // bootstrap through the time-out, not into step 2
  const double d0 = 1.0 + g * 1.0 - 0.5;
  EXPECT_NEAR(adv[2], d2, 1e-12);
  EXPECT_NEAR(adv[1], d1, 1e-12);
  EXPECT_NEAR(adv[0], d0 + g * l * d1, 1e-12);
}

TEST(Gae, EnvsAreIndependentInTimeMajorLayout) {
  // two envs, two steps; env 1 terminates at step 0
  Vector r(4), v(4), tv = Vector::Zero(4), last(2);
  r << 1.0, 10.0, 1.0, 10.0;  // (t0,e0) (t0,e1) (t1,e0) (t1,e1)
  v << 0.0, 0.0, 0.0, 0.0;
  last << 0.0, 0.0;
  Vector adv, ret;
  ComputeGae(2, 2, r, v, {0, 1, 0, 0}, {0, 0, 0, 0}, tv, last, 1.0, 1.0, adv, ret);
  EXPECT_DOUBLE_EQ(adv[0], 2.0);   // env 0 sums both rewards
  EXPECT_DOUBLE_EQ(adv[1], 10.0);  // env 1 stops at its termination
  EXPECT_DOUBLE_EQ(adv[3], 10.0);
}

TEST(Gae, NormalizeAndExplainedVariance) {
  Vector a(4);
  a << 1.0, 2.0, 3.0, 4.0;
  NormalizeAdvantages(a);
  EXPECT_NEAR(a.mean(), 0.0, 1e-12);
  EXPECT_NEAR((a.array().square().sum()) / 3.0, 1.0, 1e-6);
  Vector ret(3), val(3);
  ret << 1.0, 2.0, 3.0;
  EXPECT_DOUBLE_EQ(ExplainedVariance(ret, ret), 1.0);
  val.setConstant(2.0);
  EXPECT_DOUBLE_EQ(ExplainedVariance(val, ret), 0.0);
}

}  // namespace
}  // namespace tdes
