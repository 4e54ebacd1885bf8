// The run configuration: YAML files mapped onto plain structs whose defaults live here.
//
// Keys and meanings are documented in docs/ppo.md and docs/es.md. Loading rejects unknown keys,
// wrong types and out-of-range values with a UsageError that names the file, line and key path,
// e.g.
//   configs/reach.yaml:12:3: ppo.learning_rate: expected a number > 0, got -1
// `--set a.b=value` overrides (value parsed as YAML) are applied before validation; errors in
// them name the override instead of a line. The resolved config round-trips through
// ConfigToYaml / ConfigFromJson exactly (doubles are printed in shortest round-trip form).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace tdes {

struct EnvConfig {
  int num_envs = 512;
  // Isaac Lab's reward curriculum (the task's TaskSpec::curriculum says what it changes) applies
  // to every PPO iteration that starts at or after this many env steps; 0 = never. Refinement and
  // evaluation keep the reward the handoff checkpoint was trained on last (CurriculumActive).
  std::int64_t curriculum_env_steps = 0;
};

struct HandoffConfig {
  bool enabled = true;        // false: PPO runs to the full budget (the PPO-only arm)
  double success_rate = 0.5;  // rolling training success that triggers handoff; 0 = off
  // mean-action success at the periodic evaluation (ppo.eval_every) that triggers handoff; 0 = off.
  // The refiner's candidates act with almost no noise, so this is the success they start from,
  // while rolling training success includes PPO's exploration noise.
  double eval_success_rate = 0.0;
  int window = 200;            // finished training episodes in the rolling success
  int plateau_iterations = 0;  // iterations without a new best return; 0 = off
  // > 0: hand off once no periodic mean-action evaluation (ppo.eval_every) in this many env steps
  // has beaten the best one so far by more than plateau_margin_se binomial standard errors
  // (sqrt(p (1 - p) / eval.episodes) at the best p); 0 = off
  std::int64_t plateau_env_steps = 0;
  double plateau_margin_se = 2.0;
  // the plateau counts only once the best evaluation reached this success: a curve still flat
  // at zero has not started, it has not plateaued (the paper hands off at 40-60% success)
  double plateau_min_success = 0.4;
  double max_fraction = 0.83;  // PPO's share of total_env_steps (always on when enabled)
};

struct BudgetConfig {
  std::int64_t total_env_steps = 50000000;  // PPO + refinement, the equal-budget unit
  HandoffConfig handoff;
};

struct NetConfig {
  std::vector<int> hidden = {256, 128, 64};
  std::string activation = "elu";  // elu | tanh | relu
};

struct PpoConfig {
  int steps_per_env = 24;
  double learning_rate = 1.0e-4;
  std::string schedule = "adaptive";  // adaptive | fixed | linear
  double desired_kl = 0.01;
  double gamma = 0.99;
  double lam = 0.95;
  double clip = 0.2;
  bool value_clip = true;
  double entropy_coef = 0.006;
  // > 0: the entropy coefficient stays at entropy_coef for the first entropy_decay_start PPO env
  // steps, then moves linearly to entropy_coef_final over entropy_decay_steps more (exploration
  // early, precision late); 0 = constant. A negative final value penalizes entropy: it pulls the
  // action std down, so that the sampled policy PPO trains comes close to the mean policy
  std::int64_t entropy_decay_start = 0;
  std::int64_t entropy_decay_steps = 0;
  double entropy_coef_final = 0.0;
  double value_coef = 1.0;
  int epochs = 5;
  int minibatches = 4;
  double max_grad_norm = 1.0;
  // initial action std, one value for every action dimension or one per dimension (the learned
  // log-std starts at its log)
  std::vector<double> init_std = {1.0};
  // AR(1) correlation of the action noise from one control step to the next, per action dimension
  // (one value: every dimension); empty = 0, PPO's independent noise (rl/action_noise.h)
  std::vector<double> noise_correlation;
  bool normalize_observations = true;
  double obs_clip = 10.0;  // normalized observations are clipped to +-obs_clip
  NetConfig actor;
  NetConfig critic;
  int checkpoint_every = 50;  // iterations; 0 = only at the end
  int eval_every = 0;  // iterations between mean-action evaluations (eval.*; not counted); 0 = off
  // the policy final.ckpt holds: last (the last iterate) | best_validation (the periodic
  // evaluation with the highest mean-action success, ties to the higher return, then the earlier)
  std::string select = "last";
};

struct EsConfig {
  // tdes | gaussian | gaussian_matched | uniform | truncated_gaussian | beta | raised_cosine
  std::string method = "tdes";
  double beta = 2.0;  // shape of the symmetric Beta(beta, beta) law on [-1, 1] (method beta)
  double truncated_std =
      0.5;  // std of the normal before truncation to [-1, 1] (truncated_gaussian)
  double sigma = 0.0125;
  double sigma_decay = 0.99;
  double sigma_min = 1.0e-3;
  double learning_rate = 0.005;
  // constant: every step uses learning_rate, so with rank scores the step grows as 1 / sigma_t;
  // sigma: learning_rate x sigma_t / sigma, the paper's Algorithm 1 read literally (its eps has
  // half-width sigma, so sigma cancels from the step) (docs/es.md)
  std::string learning_rate_schedule = "constant";
  std::string optimizer = "sgd";  // sgd | adam
  double weight_decay = 0.0;
  int pairs = 32;
  int episodes_per_candidate = 1;
  double action_std = 0.01;
  double gamma =
      0.99;  // discount of the candidate fitness (the task's return, not PPO's bias-variance knob)
  // what a candidate is ranked on (docs/es.md): discounted_return (gamma) | return (undiscounted)
  // | success (the task's final-step success rate over the episodes, ties broken by return)
  std::string fitness = "discounted_return";
  // the policy final.ckpt holds: last (the last center) | best_validation (the best center
  // evaluation, generation 0's included, as ppo.select)
  std::string select = "last";
  int eval_every = 5;
  // generations between checkpoints/latest.ckpt; also written at every center evaluation, on a
  // stop signal and at the end; 0 = only then
  int checkpoint_every = 10;
};

struct EvalConfig {
  int episodes = 200;
  // eval streams (test kEvalEnv, periodic kValidationEnv) never overlap training ones or each other
  std::uint64_t seed = 1000000;
};

struct Config {
  std::string task;  // required: a registered task name
  std::uint64_t seed = 0;
  int threads = 0;  // 0 = all cores
  EnvConfig env;
  BudgetConfig budget;
  PpoConfig ppo;
  EsConfig es;
  EvalConfig eval;
};

inline const std::vector<std::string> kEsFitness = {"discounted_return", "return", "success"};
inline const std::vector<std::string> kSelectRules = {"last", "best_validation"};

inline const std::vector<std::string> kEsMethods = {
    "tdes", "gaussian",     "gaussian_matched", "uniform", "truncated_gaussian",
    "beta", "raised_cosine"};

// Whether env.curriculum_env_steps has switched the task's reward curriculum on once a run has
// used env_steps (PPO's, the count a PPO iteration starts from or a checkpoint carries).
inline bool CurriculumActive(const Config& c, std::int64_t env_steps) {
  return c.env.curriculum_env_steps > 0 && env_steps >= c.env.curriculum_env_steps;
}

// Where each key of a config being read came from, for checks that run after reading: Fail names
// the key's file:line:column (or its --set override) like the reader's own messages.
class ConfigSource {
 public:
  ConfigSource(std::string source, std::map<std::string, std::string> located)
      : source_(std::move(source)), located_(std::move(located)) {}
  // the file name (or the stand-in given to ParseConfig)
  const std::string& source() const { return source_; }
  // Throws UsageError("<where>: <path>: <what>"); a key absent from the source is named by the
  // source alone.
  [[noreturn]] void Fail(const std::string& path, const std::string& what) const;

 private:
  std::string source_;
  std::map<std::string, std::string> located_;  // key path -> "file:line:column" or "--set ..."
};

// The checks a config needs beyond its own fields, run once the fields are read and checked
// against each other. Core knows no task: the task-dependent checks (task name, action
// dimension, curriculum) are CheckTaskConfig in env/task_config.h; {} runs none.
using ConfigCheck = std::function<void(const Config&, const ConfigSource&)>;

// Reads, overrides and validates a config file. Every failure is a UsageError naming
// file:line:column and the key path (or the --set override).
Config LoadConfig(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                  const ConfigCheck& check);
// Same from YAML text; `source` stands for the file name in messages.
Config ParseConfig(const std::string& yaml, const std::string& source,
                   const std::vector<std::string>& overrides, const ConfigCheck& check);
// Applies overrides to an already resolved config (e.g. one read back from a checkpoint).
Config OverrideConfig(const Config& base, const std::vector<std::string>& overrides,
                      const ConfigCheck& check);

// The resolved config as YAML (every key, shortest round-trip doubles) and as JSON.
std::string ConfigToYaml(const Config& c);
nlohmann::json ConfigToJson(const Config& c);
// Rebuilds a config from ConfigToJson's output, validating it like a file.
Config ConfigFromJson(const nlohmann::json& j, const std::string& source, const ConfigCheck& check);

}  // namespace tdes
