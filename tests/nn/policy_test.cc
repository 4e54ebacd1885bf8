#include "tdes/nn/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tdes/core/error.h"
#include "tdes/nn/actor_critic.h"
#include "tdes/nn/adam.h"
#include "tdes/nn/gaussian.h"

namespace tdes {
namespace {

TEST(Gaussian, LogProbEntropyAndKlMatchClosedForms) {
  RowMatrix mean(1, 2), act(1, 2);
  mean << 0.5, -1.0;
  act << 1.0, 0.0;
  Vector log_std(2);
  log_std << std::log(0.5), std::log(2.0);
  Vector lp;
  GaussianLogProb(mean, log_std, act, lp);
  const double l2pi = std::log(2 * std::numbers::pi);
  const double expected =
      (-0.5 * 1.0 - std::log(0.5) - 0.5 * l2pi) + (-0.5 * 0.25 - std::log(2.0) - 0.5 * l2pi);
  EXPECT_NEAR(lp[0], expected, 1e-12);
  EXPECT_NEAR(GaussianEntropy(log_std), 2 * 0.5 * (1 + l2pi) + std::log(0.5) + std::log(2.0),
              1e-12);

  // KL(N(0,1) || N(1, 2^2)) = log 2 + (1 + 1) / 8 - 1/2 per dim
  RowMatrix m0 = RowMatrix::Zero(1, 1), m1 = RowMatrix::Constant(1, 1, 1.0);
  Vector s0 = Vector::Zero(1), s1 = Vector::Constant(1, std::log(2.0));
  Vector kl;
  GaussianKl(m0, s0, m1, s1, kl);
  EXPECT_NEAR(kl[0], std::log(2.0) + 0.25 - 0.5, 1e-12);
  GaussianKl(m0, s0, m0, s0, kl);
  EXPECT_NEAR(kl[0], 0.0, 1e-15);
}

TEST(ObsNormalizer, RunningStatisticsMatchTheWholeSample) {
  Rng rng(1);
  RowMatrix all(300, 3);
  for (Eigen::Index i = 0; i < all.size(); ++i) all.data()[i] = 3.0 + 2.0 * rng.Normal();
  ObsNormalizer n(3, true, 10.0);
  for (int b = 0; b < 3; ++b) n.Update(all.middleRows(100 * b, 100));
  const Eigen::RowVectorXd mean = all.colwise().mean();
  const Eigen::RowVectorXd var = (all.rowwise() - mean).array().square().colwise().mean();
  EXPECT_NEAR((n.mean().transpose() - mean).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR((n.var().transpose() - var).cwiseAbs().maxCoeff(), 0.0, 1e-10);
  EXPECT_EQ(n.count(), 300.0);

  // normalize and clip
  RowMatrix x(1, 3), y;
  x << n.mean()[0], n.mean()[1] + 1000.0, n.mean()[2] - 1000.0;
  n.Normalize(x, y);
  EXPECT_DOUBLE_EQ(y(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(y(0, 1), 10.0);
  EXPECT_DOUBLE_EQ(y(0, 2), -10.0);

  // frozen statistics do not move
  n.set_frozen(true);
  const Vector before = n.mean();
  n.Update(all.topRows(10) * 5.0);
  EXPECT_EQ(n.mean(), before);
}

TEST(ObsNormalizer, DisabledIsIdentity) {
  ObsNormalizer n(2, false, 1.0);
  RowMatrix x(1, 2), y;
  x << 50.0, -3.0;
  n.Update(x);
  n.Normalize(x, y);
  EXPECT_EQ(x, y);
}

TEST(Adam, FirstStepsMatchPyTorch) {
  // torch.optim.Adam(lr=0.1) on p = [1, -2] with grads g1 = [0.5, -1], g2 = [0.1, 0.3]
  Adam adam(2);
  Vector p(2), g(2);
  p << 1.0, -2.0;
  g << 0.5, -1.0;
  adam.Step(p, g, 0.1);
  // first step moves each coordinate by lr * sign(g) (up to eps)
  EXPECT_NEAR(p[0], 0.9, 1e-7);
  EXPECT_NEAR(p[1], -1.9, 1e-7);
  const double p0 = p[0];
  g << 0.1, 0.3;
  adam.Step(p, g, 0.1);
  const double m0 = 0.9 * 0.05 + 0.1 * 0.1, v0 = 0.999 * 0.00025 + 0.001 * 0.01;
  const double step0 = 0.1 * (m0 / 0.19) / (std::sqrt(v0 / (1 - 0.999 * 0.999)) + 1e-8);
  EXPECT_NEAR(p[0], p0 - step0, 1e-15);
  EXPECT_EQ(adam.steps(), 2);
}

TEST(Adam, ClipGradNorm) {
  Vector g(2);
  g << 3.0, 4.0;
  EXPECT_DOUBLE_EQ(ClipGradNorm(g, 1.0), 5.0);
  EXPECT_NEAR(g.norm(), 1.0, 1e-6);
  Vector small(2);
  small << 0.3, 0.4;
  ClipGradNorm(small, 1.0);
  EXPECT_DOUBLE_EQ(small[0], 0.3);
}

TEST(Policy, InitialStdIsOneForAllDimensionsOrOnePerDimension) {
  const Policy one(3, 2, {4}, Activation::kElu, {0.5}, false, 5.0);
  EXPECT_EQ(one.log_std(), Vector::Constant(2, std::log(0.5)));
  const Policy each(3, 2, {4}, Activation::kElu, {0.5, 2.0}, false, 5.0);
  EXPECT_EQ(each.log_std()[0], std::log(0.5));
  EXPECT_EQ(each.log_std()[1], std::log(2.0));
  EXPECT_THROW(Policy(3, 2, {4}, Activation::kElu, {0.5, 0.5, 0.5}, false, 5.0), UsageError);
}

TEST(Policy, ParametersAreTheActorVectorAndCheckpointRoundTrips) {
  ActorCritic net(5, 2, {8, 4}, Activation::kElu, {6}, Activation::kTanh, {0.7}, true, 5.0);
  net.Init(9);
  Policy& p = net.policy();
  EXPECT_EQ(p.num_parameters(), 5 * 8 + 8 + 8 * 4 + 4 + 4 * 2 + 2);
  EXPECT_NEAR(std::exp(p.log_std()[0]), 0.7, 1e-15);
  EXPECT_EQ(p.log_std()[1], p.log_std()[0]);
  Rng rng(2);
  RowMatrix obs(4, 5);
  for (Eigen::Index i = 0; i < obs.size(); ++i) obs.data()[i] = rng.Normal();
  p.normalizer().Update(obs);

  // perturbing the flat vector changes the actions
  PolicyBuffers ws;
  RowMatrix a0, a1;
  p.Act(obs, a0, ws);
  p.parameters()[3] += 0.5;
  p.Act(obs, a1, ws);
  EXPECT_GT((a0 - a1).cwiseAbs().maxCoeff(), 0.0);

  Checkpoint c;
  WritePolicy(p, c);
  const Policy q = PolicyFromCheckpoint(c);
  RowMatrix b;
  q.Act(obs, b, ws);
  EXPECT_EQ(a1, b);
  EXPECT_EQ(q.log_std(), p.log_std());

  // sampling with a fixed std draws around the mean
  RowMatrix s;
  Rng r1(5), r2(5);
  q.Sample(obs, s, r1, ws, 0.0);
  EXPECT_EQ(s, b);
  q.Sample(obs, s, r2, ws);
  EXPECT_GT((s - b).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ActorCritic, FlatTrainableVectorRoundTrips) {
  ActorCritic net(3, 2, {4}, Activation::kElu, {4}, Activation::kElu, {1.0}, false, 5.0);
  net.Init(1);
  Vector flat;
  net.GatherTrainable(flat);
  EXPECT_EQ(flat.size(), net.num_trainable());
  flat.array() += 1.0;
  net.ScatterTrainable(flat);
  Vector back;
  net.GatherTrainable(back);
  EXPECT_EQ(flat, back);
  EXPECT_EQ(net.policy().log_std()[0], 1.0);
}

}  // namespace
}  // namespace tdes
