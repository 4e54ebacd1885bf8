// PPO's rollout collection over a VecEnv (docs/ppo.md): the stochastic policy
// steps every env steps_per_env times into a time-major batch (sample t *
// num_envs + i), then GAE turns it into normalized advantages and returns.
// Time-outs bootstrap with V(final observation), terminations do not. The
// normalizer is updated with every new observation before it is normalized, as
// rsl_rl's runner does; bootstrap values use the current statistics without
// updating them.
//
// Resume: besides the batch, the rollout keeps each env's random-stream state
// at the start of its current episode and the actions it took since. WriteState
// saves them; RestoreState resets each env from that state and replays the
// actions (MuJoCo is deterministic), then checks that the replayed observations
// and streams equal the saved ones, so a resumed run continues bit-identically
// without the env layer having to serialize simulator or task state.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tdes/core/config.h"
#include "tdes/core/linalg.h"
#include "tdes/core/rng.h"
#include "tdes/env/vec_env.h"
#include "tdes/nn/actor_critic.h"
#include "tdes/nn/mlp.h"
#include "tdes/rl/action_noise.h"

namespace tdes {

struct EpisodeStat {
  double ret = 0.0;
  int length = 0;
  bool success = false;      // at the final step
  bool success_any = false;  // at any step
  bool terminated = false;
};

// what one rollout reports (a part of PpoIterationStats)
struct RolloutStats {
  int episodes = 0;  // training episodes finished during the rollout
  double mean_return = 0.0, success_rate = 0.0,
         mean_length = 0.0;  // NaN without episodes
  double explained_variance = 0.0;
  bool curriculum = false;  // the task's reward curriculum was on
  // wall time of the collection split into env stepping, policy/critic
  // inference and the rest
  double physics_seconds = 0.0, inference_seconds = 0.0, collect_seconds = 0.0;
};

class Rollout {
 public:
  // Builds the envs (streams (seed, kEnv, i)) on `threads` threads and the
  // batch storage (checked against the memory limit first), and resets every
  // env.
  Rollout(const Config& config, int threads);

  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return action_dim_; }
  Eigen::Index batch_size() const { return static_cast<Eigen::Index>(steps_) * num_envs_; }
  VecEnv& envs() { return *envs_; }
  const VecEnv& envs() const { return *envs_; }

  // Feeds the first observations to the policy's normalizer (once, after
  // construction).
  void Start(Policy& policy);
  // Collects one batch with net's policy (its normalizer updated on the way)
  // and critic; adds the env steps taken to env_steps, which also says whether
  // the reward curriculum is on.
  RolloutStats Collect(ActorCritic& net, std::int64_t& env_steps);
  // the episodes the last Collect finished
  const std::vector<EpisodeStat>& episodes() const { return episodes_; }

  // the last batch, for the update
  const RowMatrix& obs() const { return roll_obs_; }
  const RowMatrix& actions() const { return roll_actions_; }
  const RowMatrix& mean() const { return roll_mean_; }
  const Vector& log_prob() const { return roll_log_prob_; }
  const Vector& values() const { return roll_values_; }
  const Vector& advantages() const { return roll_adv_; }
  const Vector& returns() const { return roll_ret_; }
  const Vector& log_std() const { return roll_log_std_; }

  // The resume state: state.ppo's per-env entries and the action stream
  // (rngs["ppo_actions"]).
  void WriteState(nlohmann::json& state, std::map<std::string, Rng::Snapshot>& rngs) const;
  // Restores and replays WriteState's state; `mismatch` throws the UsageError
  // naming what does not fit, RuntimeError when a replay diverges. Throws
  // nlohmann::json::exception on malformed state.
  void RestoreState(const nlohmann::json& state, const std::map<std::string, Rng::Snapshot>& rngs,
                    const std::function<void(const std::string&)>& mismatch);

 private:
  void Values(const Mlp& critic, const RowMatrix& normalized_obs, Vector& out);
  // t's actions from the policy, with their log-probabilities, into the batch
  void Act(const Policy& policy, Eigen::Index k0, double& inference);
  // the time-out bootstrap values of step k0's envs that were truncated
  void BootstrapTimeOuts(const ActorCritic& net, Eigen::Index k0, double& inference);
  // rewards and done flags into the batch, episode bookkeeping and the replay
  // logs
  void Record(Eigen::Index k0);
  void Summarize(RolloutStats& stats) const;
  void Replay(const std::vector<double>& actions, const std::vector<Rng::Snapshot>& env_rng);

  Config config_;
  int steps_, num_envs_, obs_dim_ = 0, action_dim_ = 0;
  std::unique_ptr<VecEnv> envs_;
  Rng action_rng_;
  ActionNoise noise_;  // the e of a = mean + std * e (ppo.noise_correlation)

  // current observations: raw (as the envs gave them) and normalized (what the
  // policy saw)
  RowMatrix obs_raw_, obs_norm_;

  // the batch, time-major (sample t * num_envs + i)
  RowMatrix roll_obs_, roll_actions_, roll_mean_;
  Vector roll_log_prob_, roll_values_, roll_rewards_, roll_timeout_values_, roll_adv_, roll_ret_;
  std::vector<std::uint8_t> roll_terminated_, roll_truncated_;
  Vector roll_log_std_;

  // per-env episode trackers and replay logs
  std::vector<double> ep_return_;
  std::vector<int> ep_length_;
  std::vector<std::uint8_t> ep_success_any_;
  std::vector<Rng::Snapshot> episode_rng_, pre_step_rng_;
  std::vector<int> log_count_;
  RowMatrix action_log_;  // num_envs x (episode_steps * action_dim)
  std::vector<EpisodeStat> episodes_;

  // scratch
  ChunkedForwardBuffers forward_ws_;  // inference in row chunks over the env threads
  RowMatrix mean_, values_out_, actions_, final_norm_, final_rows_;
  Vector log_prob_, final_values_;
};

}  // namespace tdes
