// Where a task's physics time goes under a policy's own actions, by MuJoCo pipeline stage.
//
//   physics_profile_benchmark --checkpoint=FILE [--envs=N] [--steps=N] [--seed=N] [--integrator=I]
//   physics_profile_benchmark --task=NAME [--policy=zero|scripted] [--envs=N] [--steps=N] ...
//
// Steps N envs for a number of env steps on one thread with the checkpoint's mean actions (or zero
// or scripted actions), with mjcb_time set so that mj_step fills mjData::timer, and prints each
// stage's share of mj_step and the mean contacts, constraint rows and solver iterations per
// mj_step. env_benchmark's physics limit holds the arm still; this is the limit with the contacts
// a grasping policy makes (docs/benchmarks.md). The timers add two clock reads per timed stage
// to every mj_step. --integrator=euler|rk4|implicit replaces the scene's integrator (a what-if:
// the tasks are tuned and tested under their own), and the unstable resets are counted.
// --integrator=euler-joint-damping is Euler with each servo's velocity gain moved onto its joints'
// damping, which Euler integrates implicitly, after the controllers have read the gains; the
// servos' torque clamp then no longer includes their damping torque, so the arm's top speed falls.
// The success of the finished episodes and the arm's top joint speed (as a fraction of the FCI
// limits) show whether a what-if still does the task.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "tdes/core/checkpoint.h"
#include "tdes/core/error.h"
#include "tdes/env/panda.h"
#include "tdes/env/registry.h"
#include "tdes/env/vec_env.h"
#include "tdes/eval/evaluate.h"
#include "tdes/nn/policy.h"

namespace {

mjtNum Seconds() {
  using Clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
}

// per-env running totals of mjData's cumulative timers, which mj_resetData may clear
struct StageTotals {
  std::vector<double> seconds = std::vector<double>(mjNTIMER, 0.0);
  std::vector<double> last = std::vector<double>(mjNTIMER, 0.0);
  std::vector<int> last_number = std::vector<int>(mjNTIMER, 0);
  double contacts = 0, rows = 0, iterations = 0, samples = 0;

  void Add(const mjData& d) {
    for (int k = 0; k < mjNTIMER; ++k) {
      const bool cleared = d.timer[k].number < last_number[k];
      seconds[k] += d.timer[k].duration - (cleared ? 0.0 : last[k]);
      last[k] = d.timer[k].duration;
      last_number[k] = d.timer[k].number;
    }
    // the last substep's sizes, sampled once per env step
    contacts += d.ncon;
    rows += d.nefc;
    iterations += d.solver_iter;
    samples += 1;
  }
};

// Moves each affine servo's velocity gain kv onto the damping of the joints it drives: on a joint,
// kv gear^2; on a fixed tendon of coefficients c, kv c_i sum(c) on joint i, which is the tendon's
// damping force when its joints move together (the fingers' equality couples them).
void MoveServoDampingToJoints(mjModel* m) {
  for (int a = 0; a < m->nu; ++a) {
    mjtNum& bias_kv = m->actuator_biasprm[a * mjNBIAS + 2];
    if (m->actuator_biastype[a] != mjBIAS_AFFINE || !(bias_kv < 0.0)) continue;
    const mjtNum kv = -bias_kv;
    const int id = m->actuator_trnid[2 * a];
    if (m->actuator_trntype[a] == mjTRN_JOINT) {
      const mjtNum gear = m->actuator_gear[a * 6];
      m->dof_damping[m->jnt_dofadr[id]] += kv * gear * gear;
    } else if (m->actuator_trntype[a] == mjTRN_TENDON) {
      const int first = m->tendon_adr[id], n = m->tendon_num[id];
      mjtNum sum = 0.0;
      for (int w = first; w < first + n; ++w) sum += m->wrap_prm[w];
      for (int w = first; w < first + n; ++w) {
        if (m->wrap_type[w] != mjWRAP_JOINT) {
          throw tdes::UsageError("euler-joint-damping: actuator " + std::to_string(a) +
                                 " drives a spatial tendon; only fixed joint tendons move over");
        }
        m->dof_damping[m->jnt_dofadr[m->wrap_objid[w]]] += kv * m->wrap_prm[w] * sum;
      }
    } else {
      continue;
    }
    bias_kv = 0.0;
  }
}

std::string Flag(int argc, char** argv, const char* name, const std::string& fallback) {
  const std::string prefix = std::string("--") + name + "=";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], prefix.c_str(), prefix.size()) == 0) return argv[i] + prefix.size();
  }
  return fallback;
}

int Run(int argc, char** argv) {
  const std::string checkpoint = Flag(argc, argv, "checkpoint", "");
  const std::string policy_name = Flag(argc, argv, "policy", checkpoint.empty() ? "zero" : "mean");
  const std::string integrator = Flag(argc, argv, "integrator", "");
  const int envs = std::atoi(Flag(argc, argv, "envs", "64").c_str());
  const int steps = std::atoi(Flag(argc, argv, "steps", "500").c_str());
  const auto seed = std::strtoull(Flag(argc, argv, "seed", "1").c_str(), nullptr, 10);
  if (envs < 1 || steps < 1) {
    std::fprintf(stderr, "physics_profile_benchmark: --envs and --steps must be >= 1\n");
    return 2;
  }

  tdes::BatchPolicy policy;
  std::string task_name = Flag(argc, argv, "task", "");
  if (!checkpoint.empty()) {
    const tdes::Checkpoint c = tdes::LoadCheckpoint(checkpoint);
    task_name = c.task;
    policy = [p = tdes::PolicyFromCheckpoint(c), ws = tdes::PolicyBuffers{}](
                 tdes::VecEnv&, const tdes::RowMatrix& obs, tdes::RowMatrix& actions) mutable {
      p.Act(obs, actions, ws);
    };
  } else if (policy_name == "zero") {
    policy = tdes::ZeroPolicy();
  } else if (policy_name == "scripted") {
    policy = tdes::ScriptedPolicy();
  } else {
    std::fprintf(stderr, "physics_profile_benchmark: --policy must be zero or scripted\n");
    return 2;
  }
  if (task_name.empty()) {
    std::fprintf(stderr, "physics_profile_benchmark: give --checkpoint=FILE or --task=NAME\n");
    return 2;
  }

  const tdes::TaskEntry& task = tdes::FindTask(task_name);
  // a private copy of the scene when its integrator is replaced
  tdes::SharedModel model = tdes::LoadTaskModel(task);
  mjModel* copy = nullptr;
  const bool joint_damping = integrator == "euler-joint-damping";
  if (!integrator.empty()) {
    const int kind = integrator == "euler" || joint_damping ? mjINT_EULER
                     : integrator == "rk4"                  ? mjINT_RK4
                     : integrator == "implicit"             ? mjINT_IMPLICIT
                                                            : -1;
    if (kind < 0) {
      std::fprintf(
          stderr,
          "physics_profile_benchmark: --integrator must be euler, euler-joint-damping, rk4 "
          "or implicit\n");
      return 2;
    }
    copy = mj_copyModel(nullptr, model.get());
    copy->opt.integrator = kind;
    model = tdes::SharedModel(copy, mj_deleteModel);
  }
  tdes::VecEnv vec(task, model, envs, seed, tdes::Stream::kEvalEnv, 1);
  if (joint_damping) MoveServoDampingToJoints(copy);
  const tdes::PandaIds ids(model.get());
  std::vector<StageTotals> totals(envs);
  std::vector<double> top_speed(envs, 0.0);
  vec.set_step_hook([&](int i, const tdes::MjEnv& env) {
    totals[i].Add(*env.data());
    top_speed[i] = std::max(top_speed[i], tdes::MaxArmSpeedRatio(ids, env.data()));
  });
  mjcb_time = Seconds;
  vec.Reset();
  tdes::RowMatrix actions(envs, vec.action_dim());
  double step_seconds = 0.0;
  std::int64_t unstable = 0, finished = 0, successes = 0;
  for (int t = 0; t < steps; ++t) {
    policy(vec, vec.observations(), actions);
    const mjtNum start = Seconds();
    vec.Step(actions);
    step_seconds += Seconds() - start;
    for (const tdes::EpisodeRecord& ep : vec.finished_episodes()) {
      unstable += ep.unstable;
      finished += 1;
      successes += ep.success;
    }
  }
  mjcb_time = nullptr;

  StageTotals all;
  for (const StageTotals& s : totals) {
    for (int k = 0; k < mjNTIMER; ++k) all.seconds[k] += s.seconds[k];
    all.contacts += s.contacts;
    all.rows += s.rows;
    all.iterations += s.iterations;
    all.samples += s.samples;
  }
  const double env_steps = static_cast<double>(envs) * steps;
  const double mj_step = all.seconds[mjTIMER_STEP];
  const char* integrators[] = {"euler", "rk4", "implicit"};  // mjtIntegrator's order in 2.2
  std::printf("%s, %s actions, %d envs x %d steps, 1 thread, integrator %s, %lld unstable resets\n",
              task_name.c_str(), checkpoint.empty() ? policy_name.c_str() : checkpoint.c_str(),
              envs, steps,
              joint_damping ? "euler-joint-damping" : integrators[model->opt.integrator],
              static_cast<long long>(unstable));
  std::printf("VecEnv::Step: %.0f env steps/s; mj_step is %.1f%% of it (%.0f env steps/s)\n",
              env_steps / step_seconds, 100.0 * mj_step / step_seconds, env_steps / mj_step);
  const struct {
    int timer;
    const char* name;
  } stages[] = {
      {mjTIMER_POSITION, "position"},           {mjTIMER_POS_KINEMATICS, "  kinematics"},
      {mjTIMER_POS_INERTIA, "  inertia"},       {mjTIMER_POS_COLLISION, "  collision"},
      {mjTIMER_POS_MAKE, "  make constraints"}, {mjTIMER_POS_PROJECT, "  project constraints"},
      {mjTIMER_VELOCITY, "velocity"},           {mjTIMER_ACTUATION, "actuation"},
      {mjTIMER_ACCELERATION, "acceleration"},   {mjTIMER_CONSTRAINT, "constraint solver"}};
  const auto share = [&](double seconds) { return 100.0 * seconds / mj_step; };
  for (const auto& s : stages) {
    std::printf("  %-28s %5.1f%%\n", s.name, share(all.seconds[s.timer]));
  }
  double stages_total = 0.0;
  for (int k : {mjTIMER_POSITION, mjTIMER_VELOCITY, mjTIMER_ACTUATION, mjTIMER_ACCELERATION,
                mjTIMER_CONSTRAINT}) {
    stages_total += all.seconds[k];
  }
  // mj_step's untimed parts: the integrator (mj_implicit's velocity derivatives and factorization
  // under integrator="implicit"), sensors, energy and the state checks
  std::printf("  %-28s %5.1f%%\n", "integrator, sensors, checks", share(mj_step - stages_total));
  std::printf(
      "per mj_step (last substep of each env step): %.1f contacts, %.1f constraint rows, "
      "%.1f solver iterations\n",
      all.contacts / all.samples, all.rows / all.samples, all.iterations / all.samples);
  std::printf(
      "%lld finished episodes, success at the final step %.3f; arm's top joint speed %.2f of "
      "the FCI limit (sampled once per env step)\n",
      static_cast<long long>(finished), finished ? double(successes) / finished : 0.0,
      *std::max_element(top_speed.begin(), top_speed.end()));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const tdes::UsageError& e) {
    std::fprintf(stderr, "physics_profile_benchmark: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "physics_profile_benchmark: %s\n", e.what());
    return 1;
  }
}
