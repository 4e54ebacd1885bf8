#include "tdes/rl/ppo.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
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

constexpr double kMinLearningRate = 1e-5;
constexpr double kMaxLearningRate = 1e-2;

}  // namespace

PpoTrainer::PpoTrainer(const Config& config, int threads, std::int64_t schedule_env_steps)
    : config_(config),
      ppo_(config.ppo),
      steps_(config.ppo.steps_per_env),
      num_envs_(config.env.num_envs),
      schedule_env_steps_(schedule_env_steps),
      lr_(config.ppo.learning_rate),
      action_rng_(config.seed, Stream::kPpoActions, 0),
      shuffle_rng_(config.seed, Stream::kPpoShuffle, 0) {
  // the rollout storage and the per-env action log, checked before anything is allocated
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
  noise_ = ActionNoise(num_envs_, action_dim_, ppo_.noise_correlation);
  net_ =
      ActorCritic(obs_dim_, action_dim_, ppo_.actor.hidden, ParseActivation(ppo_.actor.activation),
                  ppo_.critic.hidden, ParseActivation(ppo_.critic.activation), ppo_.init_std,
                  ppo_.normalize_observations, ppo_.obs_clip);
  net_.Init(config.seed);
  adam_ = Adam(net_.num_trainable());

  const Eigen::Index batch = static_cast<Eigen::Index>(steps_) * num_envs_;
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
  net_.policy().normalizer().Update(obs_raw_);
  net_.policy().normalizer().Normalize(obs_raw_, obs_norm_);
}

void PpoTrainer::Values(const RowMatrix& normalized_obs, Vector& out) {
  ForwardInChunks(net_.critic(), normalized_obs, values_out_, forward_ws_, envs_->threads());
  out = values_out_.col(0);
}

PpoIterationStats PpoTrainer::Iterate() {
  PpoIterationStats stats;
  if (ppo_.schedule == "linear" && schedule_env_steps_ > 0) {
    const double progress =
        static_cast<double>(env_steps_) / static_cast<double>(schedule_env_steps_);
    lr_ = ppo_.learning_rate * std::max(0.0, 1.0 - progress);
  }
  Collect(stats);
  Update(stats);
  ++iteration_;
  stats.iteration = iteration_;
  stats.env_steps = env_steps_;
  stats.learning_rate = lr_;
  stats.action_std = net_.policy().log_std().array().exp().mean();
  stats.unstable_resets = envs_->unstable_resets();
  return stats;
}

void PpoTrainer::Collect(PpoIterationStats& stats) {
  const auto t_collect = Clock::now();
  double physics = 0.0, inference = 0.0;
  Policy& policy = net_.policy();
  ObsNormalizer& normalizer = policy.normalizer();
  const Vector log_std = policy.log_std();
  const Eigen::ArrayXd std_dev = log_std.array().exp();
  roll_log_std_ = log_std;
  episodes_.clear();
  Vector log_prob, final_values;
  // the reward curriculum switches only here, so a whole rollout sees one reward and a resumed
  // run (which restarts at an iteration boundary) sees the same one
  stats.curriculum = CurriculumActive(config_, env_steps_);
  envs_->SetCurriculum(stats.curriculum);

  for (int t = 0; t < steps_; ++t) {
    const Eigen::Index k0 = static_cast<Eigen::Index>(t) * num_envs_;
    auto t0 = Clock::now();
    ForwardInChunks(policy.actor(), obs_norm_, mean_, forward_ws_, envs_->threads());
    const RowMatrix& mean = mean_;
    const RowMatrix& noise =
        noise_.Next(action_rng_, log_count_);  // log_count_[i] = step in episode
    actions_ = mean;
    for (int i = 0; i < num_envs_; ++i) {
      for (int j = 0; j < action_dim_; ++j) actions_(i, j) += std_dev[j] * noise(i, j);
    }
    GaussianLogProb(mean, log_std, actions_, log_prob);
    roll_mean_.middleRows(k0, num_envs_) = mean;
    inference += Since(t0);

    roll_obs_.middleRows(k0, num_envs_) = obs_norm_;
    roll_actions_.middleRows(k0, num_envs_) = actions_;
    roll_log_prob_.segment(k0, num_envs_) = log_prob;

    for (int i = 0; i < num_envs_; ++i) pre_step_rng_[i] = envs_->env(i).rng().Save();
    t0 = Clock::now();
    envs_->Step(actions_);
    physics += Since(t0);
    env_steps_ += num_envs_;

    obs_raw_ = envs_->observations();
    normalizer.Update(obs_raw_);
    normalizer.Normalize(obs_raw_, obs_norm_);

    // time-outs bootstrap with the value of the finished episode's last observation
    const auto& term = envs_->terminated();
    const auto& trunc = envs_->truncated();
    int n_trunc = 0;
    for (int i = 0; i < num_envs_; ++i) n_trunc += trunc[i] ? 1 : 0;
    roll_timeout_values_.segment(k0, num_envs_).setZero();
    if (n_trunc > 0) {
      t0 = Clock::now();
      final_rows_.resize(n_trunc, obs_dim_);
      for (int i = 0, r = 0; i < num_envs_; ++i) {
        if (trunc[i]) final_rows_.row(r++) = envs_->final_observations().row(i);
      }
      normalizer.Normalize(final_rows_, final_norm_);
      Values(final_norm_, final_values);
      for (int i = 0, r = 0; i < num_envs_; ++i) {
        if (trunc[i]) roll_timeout_values_[k0 + i] = final_values[r++];
      }
      inference += Since(t0);
    }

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
  // V(s_t) of the whole rollout in one batched pass (the critic is not needed while stepping)
  auto t0 = Clock::now();
  Vector last_values;
  Values(obs_norm_, last_values);
  Values(roll_obs_, roll_values_);
  inference += Since(t0);

  ComputeGae(steps_, num_envs_, roll_rewards_, roll_values_, roll_terminated_, roll_truncated_,
             roll_timeout_values_, last_values, ppo_.gamma, ppo_.lam, roll_adv_, roll_ret_);
  stats.explained_variance = ExplainedVariance(roll_values_, roll_ret_);
  NormalizeAdvantages(roll_adv_);

  stats.episodes = static_cast<int>(episodes_.size());
  if (episodes_.empty()) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    stats.mean_return = stats.success_rate = stats.mean_length = nan;
  } else {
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
  stats.physics_seconds = physics;
  stats.inference_seconds = inference;
  stats.collect_seconds = Since(t_collect);
}

void PpoTrainer::AdaptLearningRate(double kl) {
  if (kl > 2.0 * ppo_.desired_kl) {
    lr_ = std::max(kMinLearningRate, lr_ / 1.5);
  } else if (kl > 0.0 && kl < 0.5 * ppo_.desired_kl) {
    lr_ = std::min(kMaxLearningRate, lr_ * 1.5);
  }
}

double PpoTrainer::EntropyCoef() const {
  if (ppo_.entropy_decay_steps <= 0) return ppo_.entropy_coef;
  const double progress = static_cast<double>(env_steps_ - ppo_.entropy_decay_start) /
                          static_cast<double>(ppo_.entropy_decay_steps);
  const double remaining = std::clamp(1.0 - progress, 0.0, 1.0);
  return ppo_.entropy_coef_final + (ppo_.entropy_coef - ppo_.entropy_coef_final) * remaining;
}

void PpoTrainer::Update(PpoIterationStats& stats) {
  const auto t_update = Clock::now();
  const Eigen::Index batch = static_cast<Eigen::Index>(steps_) * num_envs_;
  const Eigen::Index mb = batch / ppo_.minibatches;
  PpoLossOptions opt;
  opt.clip = ppo_.clip;
  opt.value_coef = ppo_.value_coef;
  opt.entropy_coef = EntropyCoef();
  stats.entropy_coef = opt.entropy_coef;
  opt.value_clip = ppo_.value_clip;
  opt.threads = envs_->threads();

  perm_.resize(batch);
  batch_.obs.resize(mb, obs_dim_);
  batch_.actions.resize(mb, action_dim_);
  batch_.old_mean.resize(mb, action_dim_);
  batch_.old_log_prob.resize(mb);
  batch_.advantages.resize(mb);
  batch_.returns.resize(mb);
  batch_.old_values.resize(mb);
  batch_.old_log_std = roll_log_std_;

  double policy_loss = 0.0, value_loss = 0.0, entropy = 0.0, kl = 0.0, clip_frac = 0.0, norm = 0.0;
  int updates = 0;
  for (int epoch = 0; epoch < ppo_.epochs; ++epoch) {
    for (Eigen::Index i = 0; i < batch; ++i) perm_[i] = i;
    for (Eigen::Index i = batch - 1; i > 0; --i) {
      std::swap(perm_[i], perm_[shuffle_rng_.Below(static_cast<std::uint64_t>(i) + 1)]);
    }
    for (int m = 0; m < ppo_.minibatches; ++m) {
      for (Eigen::Index r = 0; r < mb; ++r) {
        const Eigen::Index k = perm_[m * mb + r];
        batch_.obs.row(r) = roll_obs_.row(k);
        batch_.actions.row(r) = roll_actions_.row(k);
        batch_.old_mean.row(r) = roll_mean_.row(k);
        batch_.old_log_prob[r] = roll_log_prob_[k];
        batch_.advantages[r] = roll_adv_[k];
        batch_.returns[r] = roll_ret_[k];
        batch_.old_values[r] = roll_values_[k];
      }
      const PpoLossStats s = PpoLossAndGradient(net_, batch_, opt, grad_, loss_ws_);
      if (ppo_.schedule == "adaptive") AdaptLearningRate(s.kl);
      norm += ClipGradNorm(grad_, ppo_.max_grad_norm);
      net_.GatherTrainable(flat_);
      adam_.Step(flat_, grad_, lr_);
      net_.ScatterTrainable(flat_);
      policy_loss += s.surrogate;
      value_loss += s.value_loss;
      entropy += s.entropy;
      kl += s.kl;
      clip_frac += s.clip_fraction;
      ++updates;
    }
  }
  const double n = updates;
  stats.policy_loss = policy_loss / n;
  stats.value_loss = value_loss / n;
  stats.entropy = entropy / n;
  stats.approx_kl = kl / n;
  stats.clip_fraction = clip_frac / n;
  stats.grad_norm = norm / n;
  stats.update_seconds = Since(t_update);
}

void PpoTrainer::WriteCheckpoint(Checkpoint& c) const {
  const TaskSpec& spec = envs_->spec();
  c.task = config_.task;
  WritePolicy(net_.policy(), c);
  c.observation_terms.clear();
  c.action_terms.clear();
  for (const auto& t : spec.observation_terms) c.observation_terms.emplace_back(t.name, t.dim);
  for (const auto& t : spec.action_terms) c.action_terms.emplace_back(t.name, t.dim);
  c.critic.sizes = net_.critic().sizes();
  c.critic.activation = ActivationName(net_.critic().activation());
  c.critic.params.assign(net_.critic().params().data(),
                         net_.critic().params().data() + net_.critic().num_params());
  c.optimizer.kind = "adam";
  c.optimizer.steps = adam_.steps();
  c.optimizer.beta1 = adam_.beta1();
  c.optimizer.beta2 = adam_.beta2();
  c.optimizer.eps = adam_.eps();
  c.optimizer.m.assign(adam_.m().data(), adam_.m().data() + adam_.size());
  c.optimizer.v.assign(adam_.v().data(), adam_.v().data() + adam_.size());
  c.schedule.learning_rate = lr_;
  c.schedule.iteration = iteration_;
  c.env_steps.ppo = env_steps_;
  c.rngs["ppo_actions"] = action_rng_.Save();
  c.rngs["ppo_shuffle"] = shuffle_rng_.Save();
  c.config = ConfigToJson(config_);
  c.lineage.method = "ppo";
  c.lineage.stage = "ppo";

  nlohmann::json episode_rng = nlohmann::json::array(), env_rng = nlohmann::json::array();
  std::vector<double> actions;
  for (int i = 0; i < num_envs_; ++i) {
    episode_rng.push_back(ToJson(episode_rng_[i]));
    env_rng.push_back(ToJson(envs_->env(i).rng().Save()));
    const double* row = action_log_.row(i).data();
    actions.insert(actions.end(), row, row + static_cast<std::size_t>(log_count_[i]) * action_dim_);
  }
  std::vector<std::uint8_t> success_any(ep_success_any_.begin(), ep_success_any_.end());
  c.state["ppo"] = {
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
  // the AR(1) exploration noise carries over between steps, iterations and a resume
  if (noise_.correlated())
    c.state["ppo"]["action_noise"] = ToBinary(noise_.last().data(), noise_.last().size());
}

void PpoTrainer::Restore(const Checkpoint& c) {
  const auto mismatch = [](const std::string& what) {
    throw UsageError("checkpoint does not fit this run: " + what);
  };
  if (c.task != config_.task) mismatch("task '" + c.task + "', config says '" + config_.task + "'");
  if (c.actor.sizes != net_.policy().actor().sizes() ||
      c.actor.activation != ActivationName(net_.policy().actor().activation())) {
    mismatch("actor shape or activation differs from ppo.actor");
  }
  if (c.critic.sizes != net_.critic().sizes() ||
      c.critic.activation != ActivationName(net_.critic().activation())) {
    mismatch("critic shape or activation differs from ppo.critic");
  }
  if (c.normalizer.enabled != ppo_.normalize_observations)
    mismatch("ppo.normalize_observations differs");
  if (c.optimizer.kind != "adam" ||
      static_cast<int>(c.optimizer.m.size()) != net_.num_trainable()) {
    mismatch("no PPO Adam state of the right size");
  }
  if (!c.state.contains("ppo")) mismatch("no PPO resume state (not a tdes-train checkpoint)");
  const nlohmann::json& s = c.state["ppo"];
  if (!s.contains("num_envs") || s["num_envs"] != num_envs_) mismatch("env.num_envs differs");
  for (const char* key : {"ppo_actions", "ppo_shuffle"}) {
    if (!c.rngs.count(key)) mismatch(std::string("random stream '") + key + "' is missing");
  }

  Policy restored = PolicyFromCheckpoint(c);
  net_.policy() = restored;
  net_.critic().params() = Eigen::Map<const Vector>(c.critic.params.data(), c.critic.params.size());
  adam_.SetState(Eigen::Map<const Vector>(c.optimizer.m.data(), c.optimizer.m.size()),
                 Eigen::Map<const Vector>(c.optimizer.v.data(), c.optimizer.v.size()),
                 c.optimizer.steps);
  lr_ = c.schedule.learning_rate;
  iteration_ = c.schedule.iteration;
  env_steps_ = c.env_steps.ppo;
  action_rng_.Restore(c.rngs.at("ppo_actions"));
  shuffle_rng_.Restore(c.rngs.at("ppo_shuffle"));

  try {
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
      if (log_count_[i] < 0 || log_count_[i] >= max_log)
        mismatch("an env's action log is out of range");
      total += static_cast<std::size_t>(log_count_[i]) * action_dim_;
    }
    if (total != actions.size()) mismatch("the env action logs have the wrong total length");
    ep_return_ = ret;
    ep_success_any_.assign(success_any.begin(), success_any.end());
    obs_raw_ = Eigen::Map<const RowMatrix>(raw.data(), num_envs_, obs_dim_);
    obs_norm_ = Eigen::Map<const RowMatrix>(norm.data(), num_envs_, obs_dim_);
    if (noise_.correlated()) {
      if (!s.contains("action_noise"))
        mismatch("no action noise state, which ppo.noise_correlation > 0 needs");
      const std::vector<double> noise = FromBinary(s.at("action_noise"), "state.ppo.action_noise",
                                                   static_cast<long>(num_envs_) * action_dim_);
      noise_.set_last(Eigen::Map<const RowMatrix>(noise.data(), num_envs_, action_dim_));
    }

    // replay: each env restarts its current episode from the saved stream and repeats its actions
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
        if (std::bit_cast<std::uint64_t>(obs[j]) != std::bit_cast<std::uint64_t>(obs_raw_(i, j)))
          ok[i] = 0;
      }
      if (!SameSnapshot(env.rng().Save(), env_rng[i])) ok[i] = 0;
      action_log_.row(i).head(static_cast<Eigen::Index>(log_count_[i]) * action_dim_) =
          Eigen::Map<const Eigen::RowVectorXd>(
              actions.data() + offsets[i], static_cast<Eigen::Index>(log_count_[i]) * action_dim_);
    }
    for (int i = 0; i < num_envs_; ++i) {
      if (!ok[i]) {
        throw RuntimeError(
            "resume: replaying env " + std::to_string(i) +
            " did not reproduce its saved state (was the task or its scene changed, or "
            "the binary built for another CPU or with other compiler flags?)");
      }
    }
  } catch (const nlohmann::json::exception& e) {
    mismatch(std::string("malformed PPO resume state (") + e.what() + ")");
  }
}

}  // namespace tdes
