#include "tdes/env/vec_env.h"

#include <gtest/gtest.h>

#include "env/env_fixture.h"
#include "tdes/core/error.h"

namespace tdes {
namespace {

// every registered task: steps with random actions, finite outputs, no MuJoCo warnings
class EveryTask : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryTask, StepsWithRandomActionsWithoutWarningsOrNaN) {
  const long warnings_before = MujocoWarningCount();
  VecEnv envs(GetParam(), 8, /*seed=*/3, Stream::kEnv, /*threads=*/2);
  envs.Reset();
  Rng rng(11);
  RowMatrix actions(envs.num_envs(), envs.action_dim());
  const int steps = envs.spec().episode_steps + 5;  // crosses one auto-reset
  int finished = 0;
  for (int t = 0; t < steps; ++t) {
    for (int i = 0; i < actions.size(); ++i) actions.data()[i] = rng.Uniform(-1.0, 1.0);
    envs.Step(actions);
    ASSERT_TRUE(envs.observations().allFinite());
    ASSERT_TRUE(envs.rewards().allFinite());
    finished += static_cast<int>(envs.finished_episodes().size());
  }
  EXPECT_EQ(finished, envs.num_envs());
  EXPECT_EQ(envs.env_steps(), static_cast<std::int64_t>(steps) * envs.num_envs());
  EXPECT_EQ(envs.unstable_resets(), 0);
  testing::ExpectNoMujocoWarnings(envs, warnings_before);
}

TEST_P(EveryTask, SpecMatchesObservationTerms) {
  const TaskEntry& task = FindTask(GetParam());
  int obs = 0, act = 0;
  for (const auto& t : task.spec.observation_terms) obs += t.dim;
  for (const auto& t : task.spec.action_terms) act += t.dim;
  EXPECT_EQ(obs, task.spec.obs_dim);
  EXPECT_EQ(act, task.spec.action_dim);
}

// same seed, same trajectory, for 1 and 2 threads; another seed differs
TEST_P(EveryTask, DeterministicAcrossThreadCounts) {
  auto rollout = [&](int threads, std::uint64_t seed) {
    VecEnv envs(GetParam(), 4, seed, Stream::kEnv, threads);
    envs.Reset();
    Rng rng(5);
    RowMatrix actions(envs.num_envs(), envs.action_dim());
    RowMatrix trace(60, envs.num_envs() * envs.obs_dim());
    for (int t = 0; t < trace.rows(); ++t) {
      for (int i = 0; i < actions.size(); ++i) actions.data()[i] = rng.Uniform(-1.0, 1.0);
      envs.Step(actions);
      trace.row(t) = Eigen::Map<const Eigen::RowVectorXd>(envs.observations().data(),
                                                          envs.observations().size());
    }
    return trace;
  };
  const RowMatrix one = rollout(1, 7);
  const RowMatrix two = rollout(2, 7);
  EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((one - rollout(2, 8)).cwiseAbs().maxCoeff(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryTask, ::testing::ValuesIn(TaskNames()),
                         [](const auto& info) { return info.param; });

TEST(VecEnv, UnknownTaskListsValidNames) {
  try {
    VecEnv envs("no_such_task", 1, 0);
    FAIL() << "expected UsageError";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("valid: reach"), std::string::npos) << e.what();
  }
}

TEST(VecEnv, TimeOutIsTruncationWithFinalObservation) {
  VecEnv envs("reach", 2, 1, Stream::kEnv, 1);
  envs.Reset();
  RowMatrix actions = RowMatrix::Zero(2, envs.action_dim());
  const int horizon = envs.spec().episode_steps;
  for (int t = 0; t < horizon - 1; ++t) {
    envs.Step(actions);
    ASSERT_EQ(envs.truncated()[0], 0);
  }
  const RowMatrix before = envs.observations();
  envs.Step(actions);
  EXPECT_EQ(envs.truncated()[0], 1);
  EXPECT_EQ(envs.terminated()[0], 0);
  ASSERT_EQ(envs.finished_episodes().size(), 2u);
  EXPECT_EQ(envs.finished_episodes()[0].length, horizon);
  // the final observation is the post-step state, not the reset state
  EXPECT_NE(envs.final_observations().row(0), envs.observations().row(0));
  EXPECT_EQ(envs.env(0).episode_step(), 0);
  (void)before;
}

}  // namespace
}  // namespace tdes
