// lift_cube: physical sanity of the scene, the observation layout, termination, and proof that
// the task is solvable (the scripted expert) and not trivially solved (the zero policy).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "env/env_fixture.h"
#include "tdes/core/mujoco.h"
#include "tdes/env/panda.h"
#include "tdes/env/registry.h"
#include "tdes/env/vec_env.h"
#include "tdes/eval/evaluate.h"

namespace tdes {
namespace {

constexpr int kCubeQpos = 9;  // the cube's free joint follows the 9 robot joints

double Dist(const double* a, const double* b) { return mju_dist3(a, b); }

TEST(LiftCube, ZeroActionHoldsHomeAndCubeRestsOnTable) {
  const long warnings_before = MujocoWarningCount();
  VecEnv envs("lift_cube", 4, /*seed=*/21, Stream::kEnv, /*threads=*/2);
  envs.Reset();
  const mjModel* m = envs.env(0).model();
  ASSERT_EQ(m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "cube_joint")], kCubeQpos);
  const int tcp = RequireId(m, mjOBJ_SITE, "tcp");
  const RowMatrix zero = RowMatrix::Zero(envs.num_envs(), envs.action_dim());
  double tcp0[4][3], cube_settled[4][3];
  for (int i = 0; i < envs.num_envs(); ++i) {
    std::copy_n(envs.env(i).data()->site_xpos + 3 * tcp, 3, tcp0[i]);
  }
  // 2 s at 50 Hz; the cube settles into its contact within the first 0.2 s
  for (int t = 0; t < 100; ++t) {
    envs.Step(zero);
    if (t == 9) {
      for (int i = 0; i < envs.num_envs(); ++i) {
        std::copy_n(envs.env(i).data()->qpos + kCubeQpos, 3, cube_settled[i]);
      }
    }
  }
  for (int i = 0; i < envs.num_envs(); ++i) {
    const mjData* d = envs.env(i).data();
    EXPECT_LT(Dist(d->site_xpos + 3 * tcp, tcp0[i]), 0.005) << "env " << i;
    EXPECT_LT(Dist(d->qpos + kCubeQpos, cube_settled[i]), 0.001) << "env " << i;
    EXPECT_NEAR(d->qpos[kCubeQpos + 2], 0.02, 0.001) << "cube sits on the table top z = 0";
  }
  EXPECT_EQ(envs.unstable_resets(), 0);
  testing::ExpectNoMujocoWarnings(envs, warnings_before);
}

TEST(LiftCube, ObservationLayoutAndResetRanges) {
  VecEnv envs("lift_cube", 16, /*seed=*/5, Stream::kEnv, /*threads=*/1);
  envs.Reset();
  ASSERT_EQ(envs.obs_dim(), 36);
  ASSERT_EQ(envs.action_dim(), 8);
  const mjModel* m = envs.env(0).model();
  const int target_mocap = m->body_mocapid[RequireId(m, mjOBJ_BODY, "target")];
  for (int i = 0; i < envs.num_envs(); ++i) {
    const mjData* d = envs.env(i).data();
    const auto obs = envs.observations().row(i);
    // at reset: home joints, at rest
    for (int k = 0; k < 18; ++k) EXPECT_NEAR(obs[k], 0.0, 1e-12) << k;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(obs[18 + k], d->qpos[kCubeQpos + k]);
      EXPECT_EQ(obs[21 + k], d->mocap_pos[3 * target_mocap + k]);
    }
    EXPECT_GE(obs[18], 0.4);
    EXPECT_LE(obs[18], 0.6);
    EXPECT_GE(obs[19], -0.25);
    EXPECT_LE(obs[19], 0.25);
    EXPECT_EQ(obs[20], 0.02);
    EXPECT_EQ(d->qpos[kCubeQpos + 3], 1.0);  // unrotated
    EXPECT_GE(obs[21], 0.4);
    EXPECT_LE(obs[21], 0.6);
    EXPECT_GE(obs[22], -0.25);
    EXPECT_LE(obs[22], 0.25);
    EXPECT_GE(obs[23], 0.25);
    EXPECT_LE(obs[23], 0.5);
    EXPECT_EQ(obs[24], 1.0);  // identity target orientation, wxyz
    EXPECT_EQ(obs[25], 0.0);
    EXPECT_EQ(obs[26], 0.0);
    EXPECT_EQ(obs[27], 0.0);
  }
  // resets differ between envs
  EXPECT_NE(envs.observations()(0, 18), envs.observations()(1, 18));
  EXPECT_NE(envs.observations()(0, 23), envs.observations()(1, 23));
  // the last raw action comes back in the observation
  RowMatrix actions = RowMatrix::Constant(envs.num_envs(), 8, 0.25);
  actions.col(7).setConstant(-3.0);
  envs.Step(actions);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(envs.observations()(0, 28 + k), actions(0, k));
  // no lift yet: only the reaching term and the two penalties, times dt (the previous action
  // after a reset is zero)
  const auto obs = envs.observations().row(0);
  const double* cube = envs.env(0).data()->qpos + kCubeQpos;
  const double* tcp = envs.env(0).data()->site_xpos + 3 * RequireId(m, mjOBJ_SITE, "tcp");
  double action_rate = 0.0, joint_vel = 0.0;
  for (int k = 0; k < 8; ++k) action_rate += actions(0, k) * actions(0, k);
  for (int k = 0; k < 9; ++k) joint_vel += obs[9 + k] * obs[9 + k];
  const double expected =
      0.02 * (1.0 - std::tanh(Dist(cube, tcp) / 0.1) - 1e-4 * action_rate - 1e-4 * joint_vel);
  EXPECT_LT(cube[2], 0.04);
  EXPECT_NEAR(envs.rewards()[0], expected, 1e-12);
}

// the task turns the controller's joint velocity limit on: full-scale actions that flip sign
// every half second (what a flinging policy commands) keep every arm joint within the FCI limits
TEST(LiftCube, LargeActionsStayWithinJointVelocityLimits) {
  VecEnv envs("lift_cube", 2, /*seed=*/3, Stream::kEnv, /*threads=*/1);
  envs.Reset();
  const PandaIds ids(envs.env(0).model());
  RowMatrix actions(envs.num_envs(), envs.action_dim());
  double peak = 0.0;
  for (int t = 0; t < 100; ++t) {
    actions.setConstant((t / 25) % 2 == 0 ? 3.0 : -3.0);
    envs.Step(actions);
    for (int i = 0; i < envs.num_envs(); ++i) {
      peak = std::max(peak, MaxArmSpeedRatio(ids, envs.env(i).data()));
    }
  }
  // steady motion stays within 2% (JointPositionController test); reversing the command at full
  // speed overshoots briefly (measured 1.13x; 7.3x with the limit taken out)
  EXPECT_LT(peak, 1.2);
  EXPECT_GT(peak, 0.9) << "the arm should still reach its top speed";
}

TEST(LiftCube, CubeOffTheTableTerminates) {
  const TaskEntry& task = FindTask("lift_cube");
  auto env = task.make(LoadTaskModel(task));
  env->Seed(1);
  env->Reset();
  // place the cube beyond the table's far edge (x = 1.0); it falls
  mjData* d = env->mutable_data();
  d->qpos[kCubeQpos + 0] = 1.2;
  mj_forward(env->model(), d);
  const double zero[8] = {};
  bool terminated = false;
  int steps = 0;
  while (!terminated && steps < 50) {
    const StepOutcome out = env->Step(zero);
    ASSERT_FALSE(out.unstable);
    terminated = out.terminated;
    ++steps;
  }
  EXPECT_TRUE(terminated);
  EXPECT_LT(env->data()->qpos[kCubeQpos + 2], -0.05);
  // a 7 cm free fall takes about 0.12 s, 6 policy steps
  EXPECT_LE(steps, 10);
}

TEST(LiftCube, ScriptedExpertSolvesIt) {
  const long warnings_before = MujocoWarningCount();
  const TaskEntry& task = FindTask("lift_cube");
  const EvalOptions options{.episodes = 100, .seed = 2024, .threads = 2};
  const EvalResult r = Evaluate(task, LoadTaskModel(task), ScriptedPolicy(), options);
  EXPECT_GE(r.success_rate, 0.9);
  EXPECT_GE(r.success_any_rate, r.success_rate);
  EXPECT_EQ(r.unstable_resets, 0);
  EXPECT_EQ(MujocoWarningCount(), warnings_before);
  // carrying the cube earns the lifting and tracking terms: far more than reaching alone
  EXPECT_GT(r.mean_return, 0.02 * 250 * 15.0 * 0.5);
}

const DiagnosticSummary& Find(const EvalResult& r, const std::string& name) {
  for (const DiagnosticSummary& d : r.diagnostics) {
    if (d.name == name) return d;
  }
  throw std::runtime_error("no diagnostic " + name);
}

TEST(LiftCube, DiagnosticsShowTheExpertCarryingTheCubeWithTheGripperClosed) {
  const TaskEntry& task = FindTask("lift_cube");
  EvalOptions options{.episodes = 12, .seed = 2024, .threads = 2};
  const SharedModel model = LoadTaskModel(task);
  const EvalResult plain = Evaluate(task, model, ScriptedPolicy(), options);
  options.diagnose = true;
  const EvalResult r = Evaluate(task, model, ScriptedPolicy(), options);
  // watching the episodes changes nothing in them
  EXPECT_EQ(r.success_rate, plain.success_rate);
  EXPECT_EQ(r.mean_return, plain.mean_return);
  EXPECT_TRUE(plain.diagnostics.empty());
  ASSERT_EQ(r.success_rate, 1.0);
  // success is the cube within 4 cm of the target at the final step
  EXPECT_LT(Find(r, "cube_target_distance_m").max, 1.0);
  EXPECT_LT(Find(r, "cube_target_distance_m").final_mean, 0.04);
  EXPECT_EQ(Find(r, "lifted").final_mean, 1.0);
  EXPECT_GT(Find(r, "lifted").mean, 0.3);  // carried for a good part of the episode
  EXPECT_EQ(Find(r, "lifted_gripper_open").max, 0.0);
  // the reward's lift gate (height and grasp: the gripper closed, both fingers on the cube)
  // holds on every one of the expert's lifted steps
  EXPECT_EQ(Find(r, "lifted_grasped").mean, Find(r, "lifted").mean);
  EXPECT_EQ(Find(r, "grasped").final_mean, 1.0);
  EXPECT_NEAR(Find(r, "cube_height_m").min, 0.02, 0.002);    // it starts resting on the table
  EXPECT_LT(Find(r, "finger_opening_m").final_mean, 0.045);  // closed on the 4 cm cube
  EXPECT_LT(Find(r, "arm_speed_ratio").max, 1.2);
  // the expert's gripper command is +1 then -1 once (a change of 2, squared) and then held
  EXPECT_EQ(Find(r, "gripper_action_rate").max, 4.0);
  EXPECT_EQ(Find(r, "gripper_action_rate").final_mean, 0.0);
  EXPECT_GE(Find(r, "action_rate").max, Find(r, "gripper_action_rate").max);
}

// batting and open-hand carries: a cube in the air earns the lifting terms only while grasped
TEST(LiftCube, CubeInTheAirButNotGraspedEarnsNoLiftingReward) {
  const TaskEntry& task = FindTask("lift_cube");
  auto env = task.make(LoadTaskModel(task));
  for (const double gripper : {1.0, -1.0}) {  // commanded open, commanded closed
    env->Seed(3);
    env->Reset();
    std::vector<double> obs(env->spec().obs_dim);
    env->Observe(obs);
    // the cube floats at the target, far from the hand: the goal terms would pay their most
    mjData* d = env->mutable_data();
    std::copy_n(obs.begin() + 21, 3, d->qpos + kCubeQpos);
    mj_forward(env->model(), d);
    const double action[8] = {0, 0, 0, 0, 0, 0, 0, gripper};
    const StepOutcome out = env->Step(action);
    ASSERT_GT(d->qpos[kCubeQpos + 2], 0.2);
    // reaching alone pays at most 1 x 0.02; lifted and at the target would pay 36 x 0.02
    EXPECT_LT(out.reward, 0.02) << "gripper " << gripper;
  }
}

// The fingers move as fast as the servo drives them (Isaac Lab's finger PD), not at a 0.2 m/s
// rate limit: from open (0.04 m per finger) one close command moves them more than the 4 mm a
// rate-limited step would, and two get past a 4 cm cube's faces (0.02 m per finger), so
// exploration noise that closes the hand for a couple of steps can find the grasp
TEST(LiftCube, GripperClosesInTwoStepsAndReopens) {
  const TaskEntry& task = FindTask("lift_cube");
  auto env = task.make(LoadTaskModel(task));
  env->Seed(4);
  env->Reset();
  const mjData* d = env->data();
  const PandaIds ids(env->model());
  const auto finger = [&] { return 0.5 * FingerOpening(ids, d); };
  ASSERT_NEAR(finger(), 0.04, 1e-3);
  const double close[8] = {0, 0, 0, 0, 0, 0, 0, -1.0};
  const double open[8] = {0, 0, 0, 0, 0, 0, 0, 1.0};
  env->Step(close);
  EXPECT_LT(finger(), 0.04 - 0.008) << "one close command";
  env->Step(close);
  EXPECT_LT(finger(), 0.02) << "two close commands";
  for (int t = 0; t < 3; ++t) env->Step(close);
  ASSERT_LT(finger(), 0.01) << "closed";
  // reopening past a cube's faces takes three steps (at 0.2 m/s: five)
  for (int t = 0; t < 3; ++t) env->Step(open);
  EXPECT_GT(finger(), 0.025) << "three open commands";
}

TEST(LiftCube, ZeroPolicyFails) {
  const TaskEntry& task = FindTask("lift_cube");
  const EvalOptions options{.episodes = 50, .seed = 2024, .threads = 2};
  const EvalResult r = Evaluate(task, LoadTaskModel(task), ZeroPolicy(), options);
  EXPECT_EQ(r.success_rate, 0.0);
  EXPECT_EQ(r.success_any_rate, 0.0);
  EXPECT_EQ(r.unstable_resets, 0);
}

// Isaac Lab's curriculum: both penalties to -0.1 (from -1e-4), nothing else, under the same actions
// (the expert's, which move the arm and change the gripper command)
TEST(LiftCube, CurriculumRaisesBothPenaltiesToIsaacLabsFinalWeight) {
  VecEnv before("lift_cube", 2, /*seed=*/4, Stream::kEnv, /*threads=*/1);
  VecEnv after("lift_cube", 2, /*seed=*/4, Stream::kEnv, /*threads=*/1);
  after.SetCurriculum(true);
  EXPECT_FALSE(before.env(0).curriculum());
  EXPECT_TRUE(after.env(1).curriculum());
  EXPECT_FALSE(FindTask("lift_cube").spec.curriculum.empty());
  EXPECT_TRUE(FindTask("reach").spec.curriculum.empty());
  before.Reset();
  after.Reset();
  const PandaIds ids(before.env(0).model());
  const double dt = before.spec().control_dt();
  RowMatrix actions(before.num_envs(), before.action_dim());
  double largest_gap = 0.0;
  for (int t = 0; t < 150; ++t) {
    before.ScriptedActions(actions);
    before.Step(actions);
    after.Step(actions);
    ASSERT_EQ(after.observations(), before.observations()) << "step " << t;
    ASSERT_EQ(after.success(), before.success()) << "step " << t;
    for (int i = 0; i < before.num_envs(); ++i) {
      const MjEnv& e = after.env(i);
      const double sums = ActionRateL2(e.action(), e.prev_action()) + JointVelL2(ids, e.data());
      ASSERT_NEAR(before.rewards()[i] - after.rewards()[i], (0.1 - 1e-4) * sums * dt, 1e-12)
          << "step " << t << ", env " << i;
      largest_gap = std::max(largest_gap, before.rewards()[i] - after.rewards()[i]);
    }
  }
  EXPECT_GT(largest_gap, 1e-4) << "the expert's motion should cost something under the curriculum";
}

// an evaluation under the curriculum (a checkpoint trained past env.curriculum_env_steps) reports
// the return of the raised penalties; success does not depend on them
TEST(LiftCube, EvaluationUnderTheCurriculumChangesReturnsNotSuccess) {
  const TaskEntry& task = FindTask("lift_cube");
  const SharedModel model = LoadTaskModel(task);
  EvalOptions options{.episodes = 4, .seed = 77, .threads = 2};
  const EvalResult before = Evaluate(task, model, ScriptedPolicy(), options);
  options.curriculum = true;
  const EvalResult after = Evaluate(task, model, ScriptedPolicy(), options);
  EXPECT_EQ(after.success_rate, before.success_rate);
  EXPECT_EQ(after.env_steps, before.env_steps);
  EXPECT_LT(after.mean_return, before.mean_return);
  EXPECT_FALSE(before.curriculum);
  EXPECT_TRUE(after.curriculum);  // the result says which reward its returns are under
}

// lift_cube_rel is lift_cube with the target minus the cube position appended: the same resets,
// physics, rewards and successes under the same actions (the expert's, which lift the cube, so
// that the offset changes)
TEST(LiftCubeRel, IsLiftCubeObservingTheGoalOffset) {
  VecEnv plain("lift_cube", 4, /*seed=*/9, Stream::kEnv, /*threads=*/1);
  VecEnv rel("lift_cube_rel", 4, /*seed=*/9, Stream::kEnv, /*threads=*/1);
  ASSERT_EQ(rel.obs_dim(), 39);
  plain.Reset();
  rel.Reset();
  RowMatrix actions(plain.num_envs(), plain.action_dim());
  double cube_rise = 0.0;
  for (int t = 0; t < 200; ++t) {
    for (int i = 0; i < plain.num_envs(); ++i) {
      const auto a = plain.observations().row(i);
      const auto b = rel.observations().row(i);
      ASSERT_EQ(b.head(36), a) << "step " << t << ", env " << i;
      for (int k = 0; k < 3; ++k) ASSERT_EQ(b[36 + k], a[21 + k] - a[18 + k]);
    }
    // the highest cube above its resting height: the offset's z changed by as much
    cube_rise = std::max(cube_rise, rel.observations().col(20).maxCoeff() - 0.02);
    plain.ScriptedActions(actions);
    plain.Step(actions);
    rel.Step(actions);
    ASSERT_EQ(rel.rewards(), plain.rewards()) << "step " << t;
    ASSERT_EQ(rel.success(), plain.success()) << "step " << t;
  }
  EXPECT_GT(cube_rise, 0.05) << "the expert should have lifted the cube by now";
}

}  // namespace
}  // namespace tdes
