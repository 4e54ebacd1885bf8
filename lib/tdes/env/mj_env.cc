#include "tdes/env/mj_env.h"

#include <algorithm>
#include <cmath>

#include "tdes/core/error.h"

namespace tdes {

MjEnv::MjEnv(SharedModel model, TaskSpec spec)
    : model_(std::move(model)),
      data_(MakeData(model_.get())),
      spec_(std::move(spec)),
      home_key_(RequireId(model_.get(), mjOBJ_KEY, "home")),
      action_(spec_.action_dim, 0.0),
      prev_action_(spec_.action_dim, 0.0) {
  const double dt = model_->opt.timestep;
  if (std::abs(dt - spec_.physics_dt) > 1e-12) {
    throw RuntimeError(spec_.name + ": scene timestep " + std::to_string(dt) +
                       " differs from the spec's physics_dt " + std::to_string(spec_.physics_dt));
  }
}

void MjEnv::Reset() {
  mj_resetDataKeyframe(model_.get(), data_.get(), home_key_);
  std::fill(action_.begin(), action_.end(), 0.0);
  std::fill(prev_action_.begin(), prev_action_.end(), 0.0);
  episode_step_ = 0;
  ResetTask(rng_);
  mj_forward(model_.get(), data_.get());
}

StepOutcome MjEnv::Step(std::span<const double> action) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  std::copy(action_.begin(), action_.end(), prev_action_.begin());
  std::copy(action.begin(), action.end(), action_.begin());
  SetTargets(action_);

  StepOutcome out;
  for (int k = 0; k < spec_.decimation; ++k) {
    const int badqacc_before = d->warning[mjWARN_BADQACC].number;
    mj_step1(m, d);
    ApplyControl();
    mj_step2(m, d);
    if (StateIsUnstable(badqacc_before)) {
      out.unstable = true;
      return out;
    }
    AfterSubstep();
  }
  // positions-dependent quantities (site poses, contacts) of the post-step state
  mj_kinematics(m, d);
  mj_comPos(m, d);
  ++episode_step_;
  out.reward = Reward();
  out.success = IsSuccess();
  out.terminated = IsTerminated();
  out.truncated = !out.terminated && episode_step_ >= spec_.episode_steps;
  if (!std::isfinite(out.reward)) out.unstable = true;
  return out;
}

bool MjEnv::StateIsUnstable(int badqacc_before) const {
  const mjData* d = data_.get();
  if (d->warning[mjWARN_BADQACC].number != badqacc_before) return true;
  for (int i = 0; i < model_->nq; ++i) {
    if (!std::isfinite(d->qpos[i])) return true;
  }
  for (int i = 0; i < model_->nv; ++i) {
    if (!std::isfinite(d->qvel[i]) || std::abs(d->qvel[i]) > kMaxSpeed) return true;
  }
  return false;
}

}  // namespace tdes
