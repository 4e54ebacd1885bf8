#include "tdes/env/vec_env.h"

#include <omp.h>

#include <cmath>

#include "tdes/core/error.h"
#include "tdes/core/resources.h"

namespace tdes {
namespace {

bool AllFinite(const double* x, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(x[i])) return false;
  }
  return true;
}

}  // namespace

VecEnv::VecEnv(std::string_view task, int num_envs, std::uint64_t seed, Stream stream, int threads,
               double gamma)
    : VecEnv(FindTask(task), LoadTaskModel(FindTask(task)), num_envs, seed, stream, threads,
             gamma) {}

VecEnv::VecEnv(const TaskEntry& task, SharedModel model, int num_envs, std::uint64_t seed,
               Stream stream, int threads, double gamma)
    : spec_(task.spec),
      model_(std::move(model)),
      threads_(threads > 0 ? threads : omp_get_max_threads()),
      gamma_(gamma) {
  if (num_envs <= 0) throw UsageError("num_envs must be positive, got " + std::to_string(num_envs));
  RequireThreads(threads, "threads");
  // the first env says what each costs: refuse a count that cannot fit before making the rest
  envs_.push_back(task.make(model_));
  const mjData* d = envs_.back()->data();
  const double per_env = static_cast<double>(d->nbuffer) +
                         static_cast<double>(d->nstack) * sizeof(mjtNum) +
                         8.0 * (4 * spec_.obs_dim + 16);
  RequireMemory(per_env * num_envs, std::to_string(num_envs) + " envs (" + FormatBytes(per_env) +
                                        " of simulation state each)");
  envs_.reserve(num_envs);
  for (int i = 0; i < num_envs; ++i) {
    if (i > 0) envs_.push_back(task.make(model_));
    envs_[i]->Seed(StreamSeed(seed, stream, static_cast<std::uint64_t>(i)));
  }
  obs_ = RowMatrix::Zero(num_envs, spec_.obs_dim);
  final_obs_ = RowMatrix::Zero(num_envs, spec_.obs_dim);
  rewards_ = Vector::Zero(num_envs);
  terminated_.assign(num_envs, 0);
  truncated_.assign(num_envs, 0);
  success_.assign(num_envs, 0);
  running_.assign(num_envs, EpisodeRecord{});
  discount_.assign(num_envs, 1.0);
  done_.assign(num_envs, 0);
  finished_.assign(num_envs, EpisodeRecord{});
  unstable_per_env_.assign(num_envs, 0);
}

void VecEnv::ResetEnv(int i) {
  MjEnv& env = *envs_[i];
  env.Reset();
  env.Observe({obs_.row(i).data(), static_cast<std::size_t>(spec_.obs_dim)});
  running_[i] = EpisodeRecord{};
  running_[i].env = i;
  discount_[i] = 1.0;
}

void VecEnv::Reset() {
  const int n = num_envs();
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int i = 0; i < n; ++i) ResetEnv(i);
  finished_count_ = 0;
}

void VecEnv::Step(const RowMatrix& actions) {
  const int n = num_envs();
  const int od = spec_.obs_dim;
  if (actions.rows() != n || actions.cols() != spec_.action_dim) {
    throw UsageError("VecEnv::Step: actions must be " + std::to_string(n) + " x " +
                     std::to_string(spec_.action_dim));
  }
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int i = 0; i < n; ++i) {
    MjEnv& env = *envs_[i];
    const StepOutcome out =
        env.Step({actions.row(i).data(), static_cast<std::size_t>(spec_.action_dim)});
    double* obs = obs_.row(i).data();
    bool unstable = out.unstable;
    if (!unstable) {
      // the previous observation stays in final_obs_ in case this one turns out non-finite
      final_obs_.row(i) = obs_.row(i);
      env.Observe({obs, static_cast<std::size_t>(od)});
      unstable = !AllFinite(obs, od);
      if (unstable) obs_.row(i) = final_obs_.row(i);
    }
    EpisodeRecord& ep = running_[i];
    const double reward = unstable ? 0.0 : out.reward;
    rewards_[i] = reward;
    terminated_[i] = !unstable && out.terminated;
    truncated_[i] = unstable || out.truncated;
    success_[i] = !unstable && out.success;
    ep.ret += reward;
    ep.disc_ret += discount_[i] * reward;
    discount_[i] *= gamma_;
    ep.length += 1;
    ep.success = success_[i];
    ep.success_any = ep.success_any || success_[i];
    done_[i] = terminated_[i] || truncated_[i];
    if (step_hook_ && !unstable) step_hook_(i, env);
    if (done_[i]) {
      ep.terminated = terminated_[i];
      ep.unstable = unstable;
      final_obs_.row(i) = obs_.row(i);
      finished_[i] = ep;
      if (unstable) ++unstable_per_env_[i];
      ResetEnv(i);
    }
  }
  // gather in env order, serially, so the listing is independent of scheduling
  finished_count_ = 0;
  std::int64_t unstable_total = 0;
  for (int i = 0; i < n; ++i) {
    if (done_[i]) finished_[finished_count_++] = finished_[i];
    unstable_total += unstable_per_env_[i];
  }
  unstable_resets_ = unstable_total;
  env_steps_ += n;
}

void VecEnv::ScriptedActions(RowMatrix& actions) {
  const int n = num_envs();
  actions.resize(n, spec_.action_dim);
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (int i = 0; i < n; ++i) {
    envs_[i]->ScriptedAction({actions.row(i).data(), static_cast<std::size_t>(spec_.action_dim)});
  }
}

}  // namespace tdes
