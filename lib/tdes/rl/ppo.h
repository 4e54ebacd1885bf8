// PPO with rsl_rl's semantics (docs/ppo.md) over a VecEnv.
//
// One Iterate() = collect steps_per_env x num_envs transitions with the stochastic policy, GAE
// (time-outs bootstrapped with V(final observation), terminations not), advantages normalized
// over the batch, then epochs x minibatches Adam steps on the clipped PPO loss with global
// grad-norm clipping. Each epoch draws a fresh permutation from the kPpoShuffle stream (rsl_rl
// reuses one permutation for all epochs). Learning-rate schedules: adaptive (after every
// minibatch: KL > 2 desired -> lr / 1.5, 0 < KL < desired / 2 -> lr * 1.5, within [1e-5, 1e-2]),
// fixed, linear (from learning_rate to 0 over schedule_env_steps).
// The normalizer is updated with every new observation before it is normalized, as rsl_rl's
// runner does; bootstrap values use the current statistics without updating them.
//
// Resume: a checkpoint holds, besides weights, Adam, lr, normalizer and RNG streams, each env's
// random-stream state at the start of its current episode and the actions it took since. Restore
// resets each env from that state and replays the actions (MuJoCo is deterministic), then checks
// that the replayed observations and streams equal the saved ones, so a resumed run continues
// bit-identically without the env layer having to serialize simulator or task state.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "tdes/core/checkpoint.h"
#include "tdes/core/config.h"
#include "tdes/env/vec_env.h"
#include "tdes/nn/actor_critic.h"
#include "tdes/nn/adam.h"
#include "tdes/rl/action_noise.h"
#include "tdes/rl/ppo_loss.h"

namespace tdes {

struct EpisodeStat {
  double ret = 0.0;
  int length = 0;
  bool success = false;      // at the final step
  bool success_any = false;  // at any step
  bool terminated = false;
};

struct PpoIterationStats {
  std::int64_t iteration = 0;  // 1-based count of finished iterations
  std::int64_t env_steps = 0;  // total PPO env steps after this iteration
  int episodes = 0;            // training episodes finished during this iteration
  double mean_return = 0.0, success_rate = 0.0, mean_length = 0.0;  // NaN without episodes
  double policy_loss = 0.0, value_loss = 0.0, entropy = 0.0, approx_kl = 0.0;
  double clip_fraction = 0.0, explained_variance = 0.0;
  double learning_rate = 0.0;  // after the iteration's updates
  double entropy_coef = 0.0;   // the one the iteration's updates used
  bool curriculum = false;     // the task's reward curriculum was on in this rollout
  double action_std = 0.0;     // mean of exp(log_std)
  double grad_norm = 0.0;      // mean pre-clipping norm
  // wall time of the collection split into env stepping, policy/critic inference and the rest
  double physics_seconds = 0.0, inference_seconds = 0.0, collect_seconds = 0.0;
  double update_seconds = 0.0;
  std::int64_t unstable_resets = 0;
};

class PpoTrainer {
 public:
  // Builds envs (streams (seed, kEnv, i)), networks (seed, kNetworkInit) and Adam. threads <= 0
  // uses all cores. schedule_env_steps is the PPO budget the linear schedule decays over.
  PpoTrainer(const Config& config, int threads, std::int64_t schedule_env_steps);

  PpoIterationStats Iterate();

  // Fills the PPO parts of a checkpoint (networks, optimizer, schedule, env steps, streams,
  // replay state, config); the caller adds lineage and its own state.
  void WriteCheckpoint(Checkpoint& c) const;
  // Restores everything WriteCheckpoint wrote; UsageError when the checkpoint does not fit
  // this trainer (task, shapes) and RuntimeError when the env replay diverges.
  void Restore(const Checkpoint& c);

  const ActorCritic& net() const { return net_; }
  const Policy& policy() const { return net_.policy(); }
  const std::vector<EpisodeStat>& last_episodes() const { return episodes_; }
  std::int64_t env_steps() const { return env_steps_; }
  std::int64_t iteration() const { return iteration_; }
  double learning_rate() const { return lr_; }
  // the entropy coefficient of the next update (ppo.entropy_decay_steps)
  double EntropyCoef() const;
  // whether the next rollout runs with the task's reward curriculum (env.curriculum_env_steps)
  bool curriculum() const { return CurriculumActive(config_, env_steps_); }
  std::int64_t batch_size() const { return static_cast<std::int64_t>(steps_) * num_envs_; }
  void set_schedule_env_steps(std::int64_t steps) { schedule_env_steps_ = steps; }
  VecEnv& envs() { return *envs_; }

 private:
  void Collect(PpoIterationStats& stats);
  void Update(PpoIterationStats& stats);
  void Values(const RowMatrix& normalized_obs, Vector& out);
  void AdaptLearningRate(double kl);

  Config config_;
  PpoConfig ppo_;
  int steps_, num_envs_, obs_dim_, action_dim_;
  std::int64_t schedule_env_steps_;
  std::unique_ptr<VecEnv> envs_;
  ActorCritic net_;
  Adam adam_;
  double lr_;
  Rng action_rng_, shuffle_rng_;
  ActionNoise noise_;  // the e of a = mean + std * e (ppo.noise_correlation)
  std::int64_t env_steps_ = 0, iteration_ = 0;

  // current observations: raw (as the envs gave them) and normalized (what the policy saw)
  RowMatrix obs_raw_, obs_norm_;

  // rollout, time-major (sample t * num_envs + i)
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
  ChunkedForwardBuffers forward_ws_;  // rollout inference, row chunks over the env threads
  RowMatrix mean_, values_out_, actions_, final_norm_, final_rows_;
  PpoLossBuffers loss_ws_;
  PpoBatch batch_;
  Vector grad_, flat_;
  std::vector<Eigen::Index> perm_;
};

}  // namespace tdes
