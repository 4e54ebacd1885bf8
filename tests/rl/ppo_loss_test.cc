#include "tdes/rl/ppo_loss.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tdes/nn/gaussian.h"

namespace tdes {
namespace {

// a batch in which a third of the ratios fall outside the clip range and some value
// predictions move by more than the clip
PpoBatch MakeBatch(const ActorCritic& net, Rng& rng, int m) {
  const int od = net.policy().obs_dim();
  PpoBatch b;
  b.obs.resize(m, od);
  for (Eigen::Index i = 0; i < b.obs.size(); ++i) b.obs.data()[i] = rng.Normal();
  MlpBuffers ws;
  const RowMatrix mean = net.policy().actor().Forward(b.obs, ws);
  b.actions = mean;
  for (Eigen::Index i = 0; i < b.actions.size(); ++i) b.actions.data()[i] += 0.8 * rng.Normal();
  b.old_log_std = net.policy().log_std().array() + 0.1;
  b.old_mean = mean;
  for (Eigen::Index i = 0; i < b.old_mean.size(); ++i) b.old_mean.data()[i] += 0.05 * rng.Normal();
  GaussianLogProb(mean, net.policy().log_std(), b.actions, b.old_log_prob);
  for (int i = 0; i < m; ++i) b.old_log_prob[i] += 0.5 * rng.Normal();
  b.advantages.resize(m);
  b.returns.resize(m);
  b.old_values.resize(m);
  const RowMatrix v = net.critic().Forward(b.obs, ws);
  for (int i = 0; i < m; ++i) {
    b.advantages[i] = rng.Normal();
    b.returns[i] = rng.Normal();
    b.old_values[i] = v(i, 0) + 0.4 * rng.Normal();
  }
  return b;
}

class PpoLossGradient : public ::testing::TestWithParam<bool> {};

TEST_P(PpoLossGradient, MatchesCentralFiniteDifferences) {
  ActorCritic net(4, 3, {6, 5}, Activation::kElu, {7}, Activation::kTanh, {0.6}, false, 5.0);
  net.Init(17);
  Rng rng(23);
  const PpoBatch batch = MakeBatch(net, rng, 24);
  PpoLossOptions o;
  o.clip = 0.2;
  o.value_coef = 0.7;
  o.entropy_coef = 0.01;
  o.value_clip = GetParam();

  PpoLossBuffers ws;
  Vector grad;
  const PpoLossStats s = PpoLossAndGradient(net, batch, o, grad, ws);
  EXPECT_GT(s.clip_fraction, 0.1);
  EXPECT_LT(s.clip_fraction, 0.9);
  EXPECT_GT(s.kl, 0.0);

  Vector theta;
  net.GatherTrainable(theta);
  Vector scratch;
  const double h = 1e-6;
  int checked = 0;
  for (int k = 0; k < theta.size(); ++k) {
    ActorCritic plus = net, minus = net;
    Vector tp = theta, tm = theta;
    tp[k] += h;
    tm[k] -= h;
    plus.ScatterTrainable(tp);
    minus.ScatterTrainable(tm);
    const double fd = (PpoLossAndGradient(plus, batch, o, scratch, ws).loss -
                       PpoLossAndGradient(minus, batch, o, scratch, ws).loss) /
                      (2 * h);
    EXPECT_NEAR(grad[k], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "param " << k;
    ++checked;
  }
  EXPECT_EQ(checked, net.num_trainable());
}

INSTANTIATE_TEST_SUITE_P(ValueClip, PpoLossGradient, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "clipped" : "unclipped"; });

TEST(PpoLoss, EqualPoliciesGiveMinusMeanAdvantageAndZeroKl) {
  ActorCritic net(3, 2, {4}, Activation::kElu, {4}, Activation::kElu, {1.0}, false, 5.0);
  net.Init(3);
  Rng rng(4);
  PpoBatch b = MakeBatch(net, rng, 10);
  MlpBuffers ws0;
  b.old_mean = net.policy().actor().Forward(b.obs, ws0);
  b.old_log_std = net.policy().log_std();
  GaussianLogProb(b.old_mean, b.old_log_std, b.actions, b.old_log_prob);
  PpoLossOptions o;
  o.entropy_coef = 0.0;
  o.value_coef = 0.0;
  PpoLossBuffers ws;
  Vector grad;
  const PpoLossStats s = PpoLossAndGradient(net, b, o, grad, ws);
  EXPECT_NEAR(s.surrogate, -b.advantages.mean(), 1e-12);
  EXPECT_NEAR(s.kl, 0.0, 1e-14);
  EXPECT_EQ(s.clip_fraction, 0.0);
}

}  // namespace
}  // namespace tdes
