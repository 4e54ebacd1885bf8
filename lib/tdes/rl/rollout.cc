#include "tdes/rl/rollout.h"

#include <omp.h>

#include <bit>
#include <chrono>
#include <limits>

#include "tdes/core/error.h"
#include "tdes/core/resources.h"
#include "tdes/env/registry.h"
#include "tdes/nn/gaussian.h"
#include "tdes/rl/gae.h"

namespace tdes {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool SameSnapshot(const Rng::Snapshot& a, const Rng::Snapshot& b) {
  return a.s == b.s && a.has_spare == b.has_spare &&
         (!a.has_spare ||
          std::bit_cast<std::uint64_t>(a.spare) == std::bit_cast<std::uint64_t>(b.spare));
}

}  // namespace

Rollout::Rollout(const Config& config, int threads)
    : config_(config),
      steps_(config.ppo.steps_per_env),
      num_envs_(config.env.num_envs),
      action_rng_(config.seed, Stream::kPpoActions, 0) {
  // the batch storage and the per-env action log, checked before anything is
  // allocated
  const TaskSpec& spec = FindTask(config.task).spec;
  const double samples = static_cast<double>(steps_) * num_envs_;
  RequireMemory(8.0 * samples * (spec.obs_dim + 2 * spec.action_dim + 6) +
                    8.0 * num_envs_ * spec.episode_steps * spec.action_dim,
                "the PPO rollout (env.num_envs x ppo.steps_per_env = " +
                    std::to_string(static_cast<std::int64_t>(samples)) + " samples)");
  const int nthreads = threads > 0 ? threads : omp_get_max_threads();
  envs_ = std::make_unique<VecEnv>(config.task, num_envs_, config.seed, Stream::kEnv, nthreads);
  obs_dim_ = envs_->obs_dim();
  action_dim_ = envs_->action_dim();
  noise_ = ActionNoise(num_envs_, action_dim_, config.ppo.noise_correlation);

  const Eigen::Index batch = batch_size();
  roll_obs_.resize(batch, obs_dim_);
  roll_actions_.resize(batch, action_dim_);
  roll_mean_.resize(batch, action_dim_);
  roll_log_prob_.resize(batch);
  roll_values_.resize(batch);
  roll_rewards_.resize(batch);
  roll_timeout_values_.resize(batch);
  roll_terminated_.assign(batch, 0);
  roll_truncated_.assign(batch, 0);
  ep_return_.assign(num_envs_, 0.0);
  ep_length_.assign(num_envs_, 0);
  ep_success_any_.assign(num_envs_, 0);
  log_count_.assign(num_envs_, 0);
  action_log_ = RowMatrix::Zero(
      num_envs_, static_cast<Eigen::Index>(envs_->spec().episode_steps) * action_dim_);
  pre_step_rng_.resize(num_envs_);
  episode_rng_.resize(num_envs_);

  for (int i = 0; i < num_envs_; ++i) episode_rng_[i] = envs_->env(i).rng().Save();
  envs_->Reset();
  obs_raw_ = envs_->observations();
}

void Rollout::Start(Policy& policy) {
  policy.normalizer().Update(obs_raw_);
  policy.normalizer().Normalize(obs_raw_, obs_norm_);
}

void Rollout::Values(const Mlp& critic, const RowMatrix& normalized_obs, Vector& out) {
  ForwardInChunks(critic, normalized_obs, values_out_, forward_ws_, envs_->threads());
  out = values_out_.col(0);
}

RolloutStats Rollout::Collect(ActorCritic& net, std::int64_t& env_steps) {
  const auto t_collect = Clock::now();
  RolloutStats stats;
  double physics = 0.0, inference = 0.0;
  Policy& policy = net.policy();
  ObsNormalizer& normalizer = policy.normalizer();
  roll_log_std_ = policy.log_std();
  episodes_.clear();
  // the reward curriculum switches only here, so a whole rollout sees one
  // reward and a resumed run (which restarts at an iteration boundary) sees the
  // same one
  stats.curriculum = CurriculumActive(config_, env_steps);
  envs_->SetCurriculum(stats.curriculum);

  for (int t = 0; t < steps_; ++t) {
    const Eigen::Index k0 = static_cast<Eigen::Index>(t) * num_envs_;
    Act(policy, k0, inference);
    for (int i = 0; i < num_envs_; ++i) pre_step_rng_[i] = envs_->env(i).rng().Save();
    const auto t0 = Clock::now();
    envs_->Step(actions_);
    physics += Since(t0);
    env_steps += num_envs_;

    obs_raw_ = envs_->observations();
    normalizer.Update(obs_raw_);
    normalizer.Normalize(obs_raw_, obs_norm_);
    BootstrapTimeOuts(net, k0, inference);
    Record(k0);
  }
  // V(s_t) of the whole rollout in one batched pass (the critic is not needed
  // while stepping)
  const auto t0 = Clock::now();
  Vector last_values;
  Values(net.critic(), obs_norm_, last_values);
  Values(net.critic(), roll_obs_, roll_values_);
  inference += Since(t0);

  const PpoConfig& ppo = config_.ppo;
  ComputeGae(steps_, num_envs_, roll_rewards_, roll_values_, roll_terminated_, roll_truncated_,
             roll_timeout_values_, last_values, ppo.gamma, ppo.lam, roll_adv_, roll_ret_);
  stats.explained_variance = ExplainedVariance(roll_values_, roll_ret_);
  NormalizeAdvantages(roll_adv_);

  Summarize(stats);
  stats.physics_seconds = physics;
  stats.inference_seconds = inference;
  stats.collect_seconds = Since(t_collect);
  return stats;
}

void Rollout::Act(const Policy& policy, Eigen::Index k0, double& inference) {
  const auto t0 = Clock::now();
  const Eigen::ArrayXd std_dev = roll_log_std_.array().exp();
  ForwardInChunks(policy.actor(), obs_norm_, mean_, forward_ws_, envs_->threads());
  const RowMatrix& mean = mean_;
  const RowMatrix& noise = noise_.Next(action_rng_, log_count_);  // log_count_[i] = step in episode
  actions_ = mean;
  for (int i = 0; i < num_envs_; ++i) {
    for (int j = 0; j < action_dim_; ++j) actions_(i, j) += std_dev[j] * noise(i, j);
  }
  GaussianLogProb(mean, roll_log_std_, actions_, log_prob_);
  roll_mean_.middleRows(k0, num_envs_) = mean;
  inference += Since(t0);

  roll_obs_.middleRows(k0, num_envs_) = obs_norm_;
  roll_actions_.middleRows(k0, num_envs_) = actions_;
  roll_log_prob_.segment(k0, num_envs_) = log_prob_;
}

void Rollout::BootstrapTimeOuts(const ActorCritic& net, Eigen::Index k0, double& inference) {
  // time-outs bootstrap with the value of the finished episode's last
  // observation
  const auto& trunc = envs_->truncated();
  int n_trunc = 0;
  for (int i = 0; i < num_envs_; ++i) n_trunc += trunc[i] ? 1 : 0;
  roll_timeout_values_.segment(k0, num_envs_).setZero();
  if (n_trunc == 0) return;
  const auto t0 = Clock::now();
  final_rows_.resize(n_trunc, obs_dim_);
  for (int i = 0, r = 0; i < num_envs_; ++i) {
    if (trunc[i]) final_rows_.row(r++) = envs_->final_observations().row(i);
  }
  net.policy().normalizer().Normalize(final_rows_, final_norm_);
  Values(net.critic(), final_norm_, final_values_);
  for (int i = 0, r = 0; i < num_envs_; ++i) {
    if (trunc[i]) roll_timeout_values_[k0 + i] = final_values_[r++];
  }
  inference += Since(t0);
}

void Rollout::Record(Eigen::Index k0) {
  const auto& term = envs_->terminated();
  const auto& trunc = envs_->truncated();
  const Vector& rewards = envs_->rewards();
  const auto& success = envs_->success();
  for (int i = 0; i < num_envs_; ++i) {
    roll_rewards_[k0 + i] = rewards[i];
    roll_terminated_[k0 + i] = term[i];
    roll_truncated_[k0 + i] = trunc[i];
    ep_return_[i] += rewards[i];
    ep_length_[i] += 1;
    ep_success_any_[i] = ep_success_any_[i] || success[i];
    if (term[i] || trunc[i]) {
      episodes_.push_back(
          {ep_return_[i], ep_length_[i], success[i] != 0, ep_success_any_[i] != 0, term[i] != 0});
      ep_return_[i] = 0.0;
      ep_length_[i] = 0;
      ep_success_any_[i] = 0;
      episode_rng_[i] = pre_step_rng_[i];
      log_count_[i] = 0;
    } else {
      action_log_.row(i).segment(static_cast<Eigen::Index>(log_count_[i]) * action_dim_,
                                 action_dim_) = actions_.row(i);
      ++log_count_[i];
    }
  }
}

void Rollout::Summarize(RolloutStats& stats) const {
  stats.episodes = static_cast<int>(episodes_.size());
  if (episodes_.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    stats.mean_return = stats.success_rate = stats.mean_length = nan;
    return;
  }
  double ret = 0.0, succ = 0.0, len = 0.0;
  for (const auto& e : episodes_) {
    ret += e.ret;
    succ += e.success;
    len += e.length;
  }
  const double n = static_cast<double>(episodes_.size());
  stats.mean_return = ret / n;
  stats.success_rate = succ / n;
  stats.mean_length = len / n;
}

void Rollout::WriteState(nlohmann::json& state, std::map<std::string, Rng::Snapshot>& rngs) const {
  rngs["ppo_actions"] = action_rng_.Save();
  nlohmann::json episode_rng = nlohmann::json::array(), env_rng = nlohmann::json::array();
  std::vector<double> actions;
  for (int i = 0; i < num_envs_; ++i) {
    episode_rng.push_back(ToJson(episode_rng_[i]));
    env_rng.push_back(ToJson(envs_->env(i).rng().Save()));
    const double* row = action_log_.row(i).data();
    actions.insert(actions.end(), row, row + static_cast<std::size_t>(log_count_[i]) * action_dim_);
  }
  std::vector<std::uint8_t> success_any(ep_success_any_.begin(), ep_success_any_.end());
  state = {
      {"num_envs", num_envs_},
      {"obs_raw", ToBinary(obs_raw_.data(), obs_raw_.size())},
      {"obs_norm", ToBinary(obs_norm_.data(), obs_norm_.size())},
      {"episode_rng", episode_rng},
      {"env_rng", env_rng},
      {"log_count", log_count_},
      {"actions", ToBinary(actions)},
      {"ep_return", ToBinary(ep_return_)},
      {"ep_length", ep_length_},
      {"ep_success_any", success_any},
  };
  // the AR(1) exploration noise carries over between steps, iterations and a
  // resume
  if (noise_.correlated()) {
    state["action_noise"] = ToBinary(noise_.last().data(), noise_.last().size());
  }
}

void Rollout::RestoreState(const nlohmann::json& s,
                           const std::map<std::string, Rng::Snapshot>& rngs,
                           const std::function<void(const std::string&)>& mismatch) {
  action_rng_.Restore(rngs.at("ppo_actions"));
  const std::vector<double> raw =
      FromBinary(s.at("obs_raw"), "state.ppo.obs_raw", static_cast<long>(num_envs_) * obs_dim_);
  const std::vector<double> norm =
      FromBinary(s.at("obs_norm"), "state.ppo.obs_norm", static_cast<long>(num_envs_) * obs_dim_);
  const std::vector<double> ret = FromBinary(s.at("ep_return"), "state.ppo.ep_return", num_envs_);
  const std::vector<double> actions = FromBinary(s.at("actions"), "state.ppo.actions");
  log_count_ = s.at("log_count").get<std::vector<int>>();
  ep_length_ = s.at("ep_length").get<std::vector<int>>();
  const auto success_any = s.at("ep_success_any").get<std::vector<std::uint8_t>>();
  if (static_cast<int>(log_count_.size()) != num_envs_ ||
      static_cast<int>(ep_length_.size()) != num_envs_ ||
      static_cast<int>(success_any.size()) != num_envs_ ||
      s.at("episode_rng").size() != static_cast<std::size_t>(num_envs_) ||
      s.at("env_rng").size() != static_cast<std::size_t>(num_envs_)) {
    mismatch("per-env resume state has the wrong length");
  }
  std::vector<Rng::Snapshot> env_rng(num_envs_);
  std::size_t total = 0;
  const int max_log = envs_->spec().episode_steps;
  for (int i = 0; i < num_envs_; ++i) {
    episode_rng_[i] = RngSnapshotFromJson(s["episode_rng"][i], "state.ppo.episode_rng");
    env_rng[i] = RngSnapshotFromJson(s["env_rng"][i], "state.ppo.env_rng");
    if (log_count_[i] < 0 || log_count_[i] >= max_log) {
      mismatch("an env's action log is out of range");
    }
    total += static_cast<std::size_t>(log_count_[i]) * action_dim_;
  }
  if (total != actions.size()) mismatch("the env action logs have the wrong total length");
  ep_return_ = ret;
  ep_success_any_.assign(success_any.begin(), success_any.end());
  obs_raw_ = Eigen::Map<const RowMatrix>(raw.data(), num_envs_, obs_dim_);
  obs_norm_ = Eigen::Map<const RowMatrix>(norm.data(), num_envs_, obs_dim_);
  if (noise_.correlated()) {
    if (!s.contains("action_noise")) {
      mismatch("no action noise state, which ppo.noise_correlation > 0 needs");
    }
    const std::vector<double> noise = FromBinary(s.at("action_noise"), "state.ppo.action_noise",
                                                 static_cast<long>(num_envs_) * action_dim_);
    noise_.set_last(Eigen::Map<const RowMatrix>(noise.data(), num_envs_, action_dim_));
  }
  Replay(actions, env_rng);
}

// each env restarts its current episode from the saved stream and repeats its
// actions
void Rollout::Replay(const std::vector<double>& actions,
                     const std::vector<Rng::Snapshot>& env_rng) {
  std::size_t offset = 0;
  std::vector<std::size_t> offsets(num_envs_);
  for (int i = 0; i < num_envs_; ++i) {
    offsets[i] = offset;
    offset += static_cast<std::size_t>(log_count_[i]) * action_dim_;
    envs_->env(i).rng().Restore(episode_rng_[i]);
  }
  envs_->Reset();
  std::vector<std::uint8_t> ok(num_envs_, 1);
#pragma omp parallel for schedule(static) num_threads(envs_->threads())
  for (int i = 0; i < num_envs_; ++i) {
    MjEnv& env = envs_->env(i);
    for (int k = 0; k < log_count_[i]; ++k) {
      const double* a = actions.data() + offsets[i] + static_cast<std::size_t>(k) * action_dim_;
      const StepOutcome out = env.Step({a, static_cast<std::size_t>(action_dim_)});
      if (out.unstable || out.terminated || out.truncated) ok[i] = 0;
    }
    std::vector<double> obs(obs_dim_);
    env.Observe(obs);
    for (int j = 0; j < obs_dim_; ++j) {
      if (std::bit_cast<std::uint64_t>(obs[j]) != std::bit_cast<std::uint64_t>(obs_raw_(i, j))) {
        ok[i] = 0;
      }
    }
    if (!SameSnapshot(env.rng().Save(), env_rng[i])) ok[i] = 0;
    action_log_.row(i).head(static_cast<Eigen::Index>(log_count_[i]) * action_dim_) =
        Eigen::Map<const Eigen::RowVectorXd>(
            actions.data() + offsets[i], static_cast<Eigen::Index>(log_count_[i]) * action_dim_);
  }
  for (int i = 0; i < num_envs_; ++i) {
    if (!ok[i]) {
      throw RuntimeError("resume: replaying env " + std::to_string(i) +
                         " did not reproduce its saved state (was the task or its scene "
                         "changed, or "
                         "the binary built for another CPU or with other compiler flags?)");
    }
  }
}

}  // namespace tdes
