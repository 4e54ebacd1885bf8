// VecEnv: N envs of one task stepped together (OpenMP over envs), EnvPool-style flat arrays.
//
// Episode semantics, in one place:
//   Step(actions) advances every env by one policy step. For env i:
//   - rewards[i], terminated[i], truncated[i], success[i] describe that step;
//   - if the step ended the episode (terminated or truncated), final_observations() row i holds
//     the last observation of the finished episode (for bootstrapping a time-out), the env is
//     reset at once, and observations() row i is the first observation of the new episode;
//     the finished episode is listed in finished_episodes() for this step, in env order;
//   - an unstable step (NaN, bad qacc, exploding speed) is reported as truncated with reward 0,
//     its final observation is the last finite one, the env is reset and unstable_resets()
//     counts it. No NaN ever leaves VecEnv.
// Env i draws from its own stream StreamSeed(seed, stream, i): results are identical for any
// thread count. Step allocates nothing and looks up no names.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "tdes/core/linalg.h"
#include "tdes/core/rng.h"
#include "tdes/env/registry.h"

namespace tdes {

struct EpisodeRecord {
  int env = 0;
  double ret = 0.0;       // undiscounted return
  double disc_ret = 0.0;  // return discounted by VecEnv's gamma
  int length = 0;
  bool success = false;      // success at the final step
  bool success_any = false;  // success at any step
  bool terminated = false;   // true end (not a time-out or instability)
  bool unstable = false;
};

class VecEnv {
 public:
  // threads <= 0 uses all OpenMP threads; gamma only affects EpisodeRecord::disc_ret
  VecEnv(std::string_view task, int num_envs, std::uint64_t seed, Stream stream = Stream::kEnv,
         int threads = 0, double gamma = 1.0);
  VecEnv(const TaskEntry& task, SharedModel model, int num_envs, std::uint64_t seed,
         Stream stream = Stream::kEnv, int threads = 0, double gamma = 1.0);

  // Resets every env (drawing from its stream) and fills observations().
  void Reset();
  // actions: num_envs x action_dim
  void Step(const RowMatrix& actions);
  // the task's scripted expert for every env, into num_envs x action_dim
  void ScriptedActions(RowMatrix& actions);
  // switches every env's reward curriculum (MjEnv::set_curriculum)
  void SetCurriculum(bool on) {
    for (auto& e : envs_) e->set_curriculum(on);
  }
  // Called in Step for every env whose step stayed stable, on the post-step state before an
  // auto-reset, from the stepping threads (a hook may write only env i's own data). Off when empty.
  using StepHook = std::function<void(int env, const MjEnv& state)>;
  void set_step_hook(StepHook hook) { step_hook_ = std::move(hook); }

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int obs_dim() const { return spec_.obs_dim; }
  int action_dim() const { return spec_.action_dim; }
  const TaskSpec& spec() const { return spec_; }
  int threads() const { return threads_; }

  const RowMatrix& observations() const { return obs_; }
  const RowMatrix& final_observations() const { return final_obs_; }
  const Vector& rewards() const { return rewards_; }
  const std::vector<std::uint8_t>& terminated() const { return terminated_; }
  const std::vector<std::uint8_t>& truncated() const { return truncated_; }
  const std::vector<std::uint8_t>& success() const { return success_; }
  std::span<const EpisodeRecord> finished_episodes() const {
    return {finished_.data(), finished_count_};
  }
  std::int64_t unstable_resets() const { return unstable_resets_; }
  // policy steps summed over envs since construction
  std::int64_t env_steps() const { return env_steps_; }

  MjEnv& env(int i) { return *envs_[i]; }
  const SharedModel& model() const { return model_; }

 private:
  void ResetEnv(int i);

  TaskSpec spec_;
  SharedModel model_;
  std::vector<std::unique_ptr<MjEnv>> envs_;
  int threads_;
  double gamma_;
  RowMatrix obs_, final_obs_;
  Vector rewards_;
  std::vector<std::uint8_t> terminated_, truncated_, success_;
  // running episode statistics, one slot per env
  std::vector<EpisodeRecord> running_;
  std::vector<double> discount_;
  std::vector<std::uint8_t> done_;
  std::vector<EpisodeRecord> finished_;
  std::size_t finished_count_ = 0;
  std::vector<std::int64_t> unstable_per_env_;
  std::int64_t unstable_resets_ = 0;
  std::int64_t env_steps_ = 0;
  StepHook step_hook_;
};

}  // namespace tdes
