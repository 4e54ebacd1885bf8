#include "tdes/env/tasks/peg_insert.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "env/env_fixture.h"
#include "tdes/env/registry.h"
#include "tdes/eval/evaluate.h"

namespace tdes {
namespace {

constexpr double kRadialClearance = (0.0081 - 0.007986) / 2.0;

class PegInsertTest : public ::testing::Test {
 protected:
  PegInsertTest() : task_(FindTask("peg_insert")), model_(LoadTaskModel(task_)) {}

  std::unique_ptr<PegInsert> MakeEnv(std::uint64_t seed) {
    auto env = std::make_unique<PegInsert>(model_);
    env->Seed(seed);
    return env;
  }

  // peg root in the hand frame
  std::array<double, 3> PegInHand(const PegInsert& env) const {
    const mjModel* m = env.model();
    const mjData* d = env.data();
    const int hand = RequireId(m, mjOBJ_BODY, "hand");
    double rel[3];
    std::array<double, 3> local;
    mju_sub3(rel, env.peg_root(), d->xpos + 3 * hand);
    mju_mulMatTVec(local.data(), d->xmat + 9 * hand, rel, 3, 3);
    return local;
  }

  const TaskEntry& task_;
  SharedModel model_;
};

TEST_F(PegInsertTest, ResetPlacesThePegInTheClosedHandWithoutOverlap) {
  for (int seed = 0; seed < 8; ++seed) {
    auto env = MakeEnv(seed);
    env->Reset();
    const mjData* d = env->data();
    EXPECT_LT(env->reset_ik_position_error(), 1e-5);
    EXPECT_LT(env->reset_ik_rotation_error(), 1e-4);
    EXPECT_LE(env->placement_overlap(), 0.0) << "the peg starts interpenetrating";
    // the fingers closed on the 7.986 mm peg (pad faces 1.5 mm beyond the finger joints)
    EXPECT_NEAR(d->qpos[7], 0.003993 - 0.0015, 2e-4);
    // peg axis along the hand's z, root 0.112071 + 0.032392 m from the hand (+-3 mm noise)
    const auto local = PegInHand(*env);
    EXPECT_LT(std::abs(local[0]), 0.0035);
    EXPECT_LT(std::abs(local[1]), 5e-4);
    EXPECT_NEAR(local[2], 0.112071 + 0.032392, 0.0035);
    // hovering above the hole: nothing but the fingers touches the peg
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      if (con.geom1 != env->peg_geom() && con.geom2 != env->peg_geom()) continue;
      const int other = con.geom1 == env->peg_geom() ? con.geom2 : con.geom1;
      const std::string body =
          mj_id2name(env->model(), mjOBJ_BODY, env->model()->geom_bodyid[other]);
      EXPECT_TRUE(body == "left_finger" || body == "right_finger") << body;
    }
    EXPECT_GT(env->HeightAboveBottom(), 0.025 + 0.003);
    std::vector<double> obs(PegInsert::kObsDim);
    env->Observe(obs);
    const double* tip =
        d->site_xpos + 3 * RequireId(env->model(), mjOBJ_SITE, "fingertip_centered");
    for (int k = 0; k < 3; ++k) {
      const double hole_tip = env->hole_root()[k] + (k == 2 ? 0.025 : 0.0);
      EXPECT_NEAR(obs[k], tip[k] - hole_tip, 0.005) << "observation noise is N(0, 1 mm^2)";
    }
    EXPECT_NEAR(std::sqrt(obs[3] * obs[3] + obs[4] * obs[4] + obs[5] * obs[5] + obs[6] * obs[6]),
                1.0, 1e-9);
    // velocities and smoothed actions start at rest (Isaac Lab 3.x)
    for (int k = 7; k < PegInsert::kObsDim; ++k) EXPECT_NEAR(obs[k], 0.0, 1e-9) << k;
  }
}

// with zero action the target follows the fingertip, so only damping and the compensation
// terms hold the pose: q_null is the reset posture (no null-space swing) and the peg's weight is
// compensated. The one exception is by design: the target is clipped to +-5 cm of the noisy hole
// tip per axis, and the reset may put the hand up to 5.7 cm above it; then the fingertip must
// settle at the bound instead (seed 101 starts 5.6 cm above)
TEST_F(PegInsertTest, ZeroActionHoldsThePoseAndThePeg) {
  constexpr double kBound = 0.05;
  const long warnings = MujocoWarningCount();
  int clipped = 0;
  for (int seed = 0; seed < 8; ++seed) {
    auto env = MakeEnv(100 + seed);
    env->Reset();
    const int tip = RequireId(env->model(), mjOBJ_SITE, "fingertip_centered");
    std::vector<double> obs(PegInsert::kObsDim);
    env->Observe(obs);  // obs[0:3] = fingertip - noisy hole tip
    double expected[3];
    for (int k = 0; k < 3; ++k) {
      const double rel = obs[k];
      const double bounded = std::clamp(rel, -kBound, kBound);
      expected[k] = env->data()->site_xpos[3 * tip + k] + (bounded - rel);
      clipped += bounded != rel;
    }
    const auto peg0 = PegInHand(*env);
    const std::array<double, 6> zero{};
    for (int t = 0; t < 30; ++t) {  // 2 s
      const StepOutcome out = env->Step(zero);
      ASSERT_FALSE(out.unstable);
      EXPECT_FALSE(out.success);
    }
    EXPECT_LT(mju_dist3(expected, env->data()->site_xpos + 3 * tip), 5e-3)
        << "TCP drift, seed " << 100 + seed;
    const auto peg1 = PegInHand(*env);
    EXPECT_LT(std::hypot(peg1[0] - peg0[0], peg1[1] - peg0[1], peg1[2] - peg0[2]), 1.5e-3)
        << "the peg slipped in the hand";
    for (int w = 0; w < mjNWARNING; ++w) EXPECT_EQ(env->data()->warning[w].number, 0);
  }
  EXPECT_GE(clipped, 1) << "no episode tests the bound";
  EXPECT_EQ(MujocoWarningCount(), warnings);
}

// striking the hole's rim must not pivot the held peg in the hand: the hand moves down and
// sideways at full speed toward a point 7 mm off the hole's axis while twisting (what the PPO
// policy trained under Isaac Lab's finger gains did), so the peg hits the rim and presses on it.
// Factory's finger gains (19 N of grip here) and the pads' torsional friction keep it within 2.7
// degrees of the hand's axis; Isaac Lab's 2000/100 tendon gains (2.5 N) let it tilt 2.5-42
// degrees in the same motion.
TEST_F(PegInsertTest, StrikingTheRimDoesNotPivotThePegInTheHand) {
  for (int seed = 0; seed < 4; ++seed) {
    auto env = MakeEnv(200 + seed);
    env->Reset();
    const mjModel* m = env->model();
    const int hand = RequireId(m, mjOBJ_BODY, "hand");
    const int peg = RequireId(m, mjOBJ_BODY, "peg");
    std::vector<double> obs(PegInsert::kObsDim);
    std::array<double, 6> action{};
    double max_tilt = 0.0;
    for (int t = 0; t < 60; ++t) {  // 4 s
      env->Observe(obs);            // obs[0:3] = fingertip - noisy hole tip
      action[0] = std::clamp((0.007 - obs[0]) / 0.02, -1.0, 1.0);
      action[1] = std::clamp(-obs[1] / 0.02, -1.0, 1.0);
      action[2] = -1.0;
      action[5] = 1.0;
      ASSERT_FALSE(env->Step(action).unstable);
      // angle between the peg's axis and the hand's z axis (column 2 of each xmat)
      const mjData* d = env->data();
      double dot = 0.0;
      for (int r = 0; r < 3; ++r) {
        dot += d->xmat[9 * peg + 3 * r + 2] * d->xmat[9 * hand + 3 * r + 2];
      }
      max_tilt =
          std::max(max_tilt, std::acos(std::min(1.0, std::abs(dot))) * 180.0 / std::numbers::pi);
    }
    EXPECT_LT(max_tilt, 5.0) << "degrees, seed " << 200 + seed;
  }
}

TEST_F(PegInsertTest, SuccessTestMatchesTheGeometry) {
  auto env = MakeEnv(5);
  env->Reset();
  const mjModel* m = env->model();
  mjData* d = env->mutable_data();
  const int joint = RequireId(m, mjOBJ_JOINT, "peg_joint");
  double* q = d->qpos + m->jnt_qposadr[joint];
  auto place = [&](double dx, double dz) {
    q[0] = env->hole_root()[0] + dx;
    q[1] = env->hole_root()[1];
    q[2] = env->hole_root()[2] + dz;
    q[3] = 1.0;
    q[4] = q[5] = q[6] = 0.0;
    mj_kinematics(m, d);
  };
  place(0.0, 0.0005);
  EXPECT_TRUE(env->IsSuccess());
  EXPECT_TRUE(env->Engaged());
  place(0.0, 0.002);
  EXPECT_FALSE(env->IsSuccess());
  EXPECT_TRUE(env->Engaged());
  place(0.0, 0.023);
  EXPECT_FALSE(env->Engaged());
  place(0.003, 0.0);
  EXPECT_FALSE(env->IsSuccess());
  EXPECT_FALSE(env->Engaged());
}

// 30 episodes here (about 20 s on 2 busy cores); the 100-episode version is
// tests/long/peg_insert_expert_test.cc
TEST_F(PegInsertTest, ScriptedExpertInsertsAndZeroPolicyDoesNot) {
  const long warnings = MujocoWarningCount();
  EvalOptions options{.episodes = 30, .seed = 2024, .threads = 2};
  const EvalResult scripted = Evaluate(task_, model_, ScriptedPolicy(), options);
  EXPECT_GE(scripted.success_rate, 0.9);
  EXPECT_EQ(scripted.unstable_resets, 0);
  options.episodes = 16;
  const EvalResult zero = Evaluate(task_, model_, ZeroPolicy(), options);
  EXPECT_LE(zero.success_any_rate, 0.05);
  EXPECT_EQ(zero.unstable_resets, 0);
  EXPECT_EQ(MujocoWarningCount(), warnings);
}

// success cannot be faked by pushing through the walls: during scripted insertions the peg's
// true overlap with the walls stays far below the 2.5 mm lateral tolerance and, in the median
// episode, below the 0.057 mm radial clearance
TEST_F(PegInsertTest, ScriptedInsertionDoesNotPassThroughTheWalls) {
  constexpr int kEpisodes = 16;
  std::vector<std::unique_ptr<PegInsert>> envs;
  for (int i = 0; i < kEpisodes; ++i) envs.push_back(MakeEnv(7000 + i));
  std::vector<double> wall(kEpisodes), depth(kEpisodes);
  std::vector<int> success(kEpisodes, 0), warnings(kEpisodes, 0);
#pragma omp parallel for num_threads(2) schedule(static)
  for (int i = 0; i < kEpisodes; ++i) {
    PegInsert& env = *envs[i];
    env.Reset();
    std::array<double, PegInsert::kActionDim> action{};
    for (int t = 0; t < env.spec().episode_steps; ++t) {
      env.ScriptedAction(action);
      success[i] = env.Step(action).success;
    }
    wall[i] = env.max_wall_penetration();
    depth[i] = env.max_contact_depth();
    warnings[i] = DataWarningCount(env.data());
  }
  int successes = 0;
  for (int i = 0; i < kEpisodes; ++i) {
    successes += success[i];
    EXPECT_EQ(warnings[i], 0);
    EXPECT_LT(wall[i], 1e-3) << "episode " << i;
    EXPECT_LT(depth[i], 1e-3) << "episode " << i;
  }
  EXPECT_GE(successes, kEpisodes * 9 / 10);
  std::sort(wall.begin(), wall.end());
  EXPECT_LT(wall[kEpisodes / 2], kRadialClearance);
}

}  // namespace
}  // namespace tdes
