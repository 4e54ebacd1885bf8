#include "tdes/rl/ppo.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tdes/core/config.h"
#include "tdes/core/error.h"
#include "tdes/env/task_config.h"

namespace tdes {
namespace {

Config SmallReach(int num_envs = 8) {
  Config c = ParseConfig("task: reach\n", "test", {}, CheckTaskConfig);
  c.env.num_envs = num_envs;
  c.ppo.steps_per_env = 24;
  c.ppo.epochs = 2;
  c.ppo.minibatches = 2;
  c.ppo.learning_rate = 1e-3;
  c.ppo.init_std = {0.5};
  c.ppo.actor.hidden = {32, 32};
  c.ppo.critic.hidden = {32, 32};
  c.seed = 3;
  return c;
}

Vector Trainable(const PpoTrainer& t) {
  Vector v;
  t.net().GatherTrainable(v);
  return v;
}

TEST(PpoTrainer, SameSeedIsBitIdenticalAndSeedsDiffer) {
  PpoTrainer a(SmallReach(), 2, 0), b(SmallReach(), 2, 0);
  Config other = SmallReach();
  other.seed = 4;
  PpoTrainer c(other, 2, 0);
  for (int k = 0; k < 3; ++k) {
    a.Iterate();
    b.Iterate();
    c.Iterate();
  }
  EXPECT_EQ(Trainable(a), Trainable(b));
  EXPECT_NE(Trainable(a), Trainable(c));
  EXPECT_EQ(a.env_steps(), 3 * 8 * 24);
  EXPECT_EQ(a.policy().normalizer().mean(), b.policy().normalizer().mean());
}

TEST(PpoTrainer, ThreadCountDoesNotChangeResults) {
  PpoTrainer a(SmallReach(), 1, 0), b(SmallReach(), 2, 0);
  for (int k = 0; k < 2; ++k) {
    a.Iterate();
    b.Iterate();
  }
  EXPECT_EQ(Trainable(a), Trainable(b));
}

// checkpoint mid-episode (24-step iterations inside 250-step episodes), restore into a fresh
// trainer: the env replay must reproduce every env and the run continues bit-identically; with
// correlated action noise (ppo.noise_correlation) the noise carried over is restored too
TEST(PpoTrainer, RestoreContinuesBitIdentically) {
  for (const std::vector<double>& rho : {std::vector<double>{}, std::vector<double>{0.9}}) {
    Config config = SmallReach();
    config.ppo.noise_correlation = rho;
    PpoTrainer full(config, 2, 0);
    for (int k = 0; k < 4; ++k) full.Iterate();

    PpoTrainer first(config, 2, 0);
    for (int k = 0; k < 2; ++k) first.Iterate();
    Checkpoint c;
    first.WriteCheckpoint(c);
    EXPECT_EQ(c.state["ppo"].contains("action_noise"), !rho.empty());
    const Checkpoint loaded = CheckpointFromJson(CheckpointToJson(c), "memory");
    PpoTrainer resumed(config, 2, 0);
    resumed.Restore(loaded);
    EXPECT_EQ(resumed.iteration(), 2);
    PpoIterationStats last;
    for (int k = 0; k < 2; ++k) last = resumed.Iterate();
    EXPECT_EQ(Trainable(resumed), Trainable(full)) << rho.size();
    EXPECT_EQ(resumed.learning_rate(), full.learning_rate());
    EXPECT_EQ(resumed.env_steps(), full.env_steps());
    EXPECT_EQ(last.iteration, 4);
  }
}

// correlated noise changes what PPO explores (and so its result); a checkpoint without the noise
// state cannot continue such a run exactly, so it is refused
TEST(PpoTrainer, NoiseCorrelationChangesTheRunAndNeedsItsStateToResume) {
  Config independent = SmallReach(), correlated = SmallReach();
  correlated.ppo.noise_correlation = {0.9};
  PpoTrainer a(independent, 2, 0), b(correlated, 2, 0);
  a.Iterate();
  b.Iterate();
  EXPECT_NE(Trainable(a), Trainable(b));
  Checkpoint c;
  a.WriteCheckpoint(c);
  PpoTrainer resumed(correlated, 2, 0);
  EXPECT_THROW(resumed.Restore(c), UsageError);
}

TEST(PpoTrainer, RestoreRejectsAnotherShape) {
  PpoTrainer a(SmallReach(), 2, 0);
  Checkpoint c;
  a.WriteCheckpoint(c);
  Config wide = SmallReach();
  wide.ppo.actor.hidden = {16};
  PpoTrainer b(wide, 2, 0);
  EXPECT_THROW(b.Restore(c), UsageError);
}

TEST(PpoTrainer, IterationStatsAreConsistent) {
  PpoTrainer t(SmallReach(), 2, 0);
  PpoIterationStats s;
  // 11 iterations x 24 steps = 264 > 250: every env finishes one time-out episode
  int episodes = 0;
  for (int k = 0; k < 11; ++k) {
    s = t.Iterate();
    episodes += s.episodes;
    EXPECT_TRUE(std::isfinite(s.policy_loss));
    EXPECT_TRUE(std::isfinite(s.value_loss));
    EXPECT_GT(s.learning_rate, 0.0);
    EXPECT_GE(s.clip_fraction, 0.0);
    EXPECT_LE(s.clip_fraction, 1.0);
    EXPECT_GE(s.approx_kl, 0.0);
  }
  EXPECT_EQ(episodes, 8);
  EXPECT_GT(s.physics_seconds, 0.0);
  EXPECT_LE(s.physics_seconds + s.inference_seconds, s.collect_seconds * 1.0001);
}

// ppo.entropy_decay_start / entropy_decay_steps: the coefficient each update uses holds, then
// falls linearly with the env steps collected before it, and stays at 0 past the decay
TEST(PpoTrainer, EntropyCoefficientHoldsThenDecaysLinearlyToZero) {
  Config c = SmallReach();
  c.ppo.entropy_coef = 0.004;
  c.ppo.entropy_decay_start = 2 * 8 * 24;  // two iterations
  c.ppo.entropy_decay_steps = 4 * 8 * 24;  // four more
  PpoTrainer t(c, 2, 0);
  for (const double expected : {0.004, 0.004, 0.003, 0.002, 0.001, 0.0, 0.0}) {
    const PpoIterationStats s = t.Iterate();  // collects 8 x 24 steps, then updates
    EXPECT_NEAR(s.entropy_coef, expected, 1e-15) << "iteration " << s.iteration;
  }
  c.ppo.entropy_decay_steps = 0;  // constant
  PpoTrainer constant(c, 2, 0);
  EXPECT_EQ(constant.Iterate().entropy_coef, 0.004);
  EXPECT_EQ(constant.Iterate().entropy_coef, 0.004);
}

// ppo.entropy_coef_final: the same decay ends at a chosen value, here a negative one (an entropy
// penalty that pulls the action std down), and holds it
TEST(PpoTrainer, EntropyCoefficientDecaysToItsFinalValue) {
  Config c = SmallReach();
  c.ppo.entropy_coef = 0.004;
  c.ppo.entropy_coef_final = -0.002;
  c.ppo.entropy_decay_start = 2 * 8 * 24;
  c.ppo.entropy_decay_steps = 4 * 8 * 24;
  PpoTrainer t(c, 2, 0);
  for (const double expected : {0.004, 0.004, 0.0025, 0.001, -0.0005, -0.002, -0.002}) {
    const PpoIterationStats s = t.Iterate();
    EXPECT_NEAR(s.entropy_coef, expected, 1e-15) << "iteration " << s.iteration;
  }
  // the penalty does what it is for: the same run ends with a smaller action std under it
  auto final_std = [&](double final_coef) {
    c.ppo.entropy_coef_final = final_coef;
    PpoTrainer run(c, 2, 0);
    double std = 0.0;
    for (int i = 0; i < 8; ++i) std = run.Iterate().action_std;
    return std;
  };
  EXPECT_LT(final_std(-0.05), final_std(0.0));
}

// env.curriculum_env_steps: the task's reward curriculum is on from the first iteration that
// starts at the mark; the run is the same up to it and differs after, and a resume across the
// switch is still exact (the state is derived from the env steps)
TEST(PpoTrainer, RewardCurriculumSwitchesAtItsEnvStepMark) {
  Config c = ParseConfig("task: lift_cube\n", "test", {}, CheckTaskConfig);
  c.env.num_envs = 4;
  c.ppo.steps_per_env = 16;
  c.ppo.epochs = 1;
  c.ppo.minibatches = 2;
  c.ppo.actor.hidden = c.ppo.critic.hidden = {16};
  Config with = c;
  with.env.curriculum_env_steps = 2 * 4 * 16;  // two iterations
  PpoTrainer plain(c, 1, 0), curriculum(with, 1, 0);
  for (const bool expected : {false, false, true, true}) {
    const PpoIterationStats a = plain.Iterate(), b = curriculum.Iterate();
    EXPECT_FALSE(a.curriculum);
    EXPECT_EQ(b.curriculum, expected) << "iteration " << b.iteration;
    EXPECT_EQ(curriculum.envs().env(3).curriculum(), expected);
    if (expected) {
      EXPECT_NE(Trainable(curriculum), Trainable(plain)) << "iteration " << b.iteration;
    } else {
      EXPECT_EQ(Trainable(curriculum), Trainable(plain)) << "iteration " << b.iteration;
    }
  }
  EXPECT_TRUE(curriculum.curriculum());

  PpoTrainer first(with, 1, 0);
  first.Iterate();
  first.Iterate();
  EXPECT_TRUE(first.curriculum());  // the next rollout is the first with it
  Checkpoint ckpt;
  first.WriteCheckpoint(ckpt);
  PpoTrainer resumed(with, 1, 0);
  resumed.Restore(CheckpointFromJson(CheckpointToJson(ckpt), "memory"));
  resumed.Iterate();
  resumed.Iterate();
  EXPECT_EQ(Trainable(resumed), Trainable(curriculum));
}

// a short seeded run on reach improves the mean episode return (deterministic: same binary,
// same numbers; measured -0.171 -> -0.121 over 32k env steps, seed 3)
TEST(PpoTrainer, ImprovesReachReturnInAShortRun) {
  Config c = SmallReach(32);
  c.ppo.epochs = 5;
  c.ppo.minibatches = 4;
  c.ppo.init_std = {0.3};
  c.ppo.desired_kl = 0.05;
  c.ppo.entropy_coef = 0.0;
  PpoTrainer t(c, 2, 0);
  double first = NAN, last = NAN;
  for (int k = 0; k < 42; ++k) {
    const PpoIterationStats s = t.Iterate();
    if (s.episodes > 0 && std::isnan(first)) first = s.mean_return;
    if (s.episodes > 0) last = s.mean_return;
  }
  ASSERT_TRUE(std::isfinite(first));
  EXPECT_GT(last, first + 0.03) << "first " << first << " last " << last;
}

}  // namespace
}  // namespace tdes
