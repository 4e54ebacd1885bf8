// tdes-eval: list tasks, evaluate policies (and, later, statistics over results).
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "tdes/core/app.h"
#include "tdes/core/checkpoint.h"
#include "tdes/core/error.h"
#include "tdes/core/resources.h"
#include "tdes/env/registry.h"
#include "tdes/eval/evaluate.h"
#include "tdes/eval/stats.h"
#include "tdes/nn/policy.h"

namespace {

void WriteJsonFile(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  if (!out) throw tdes::UsageError("cannot write " + path);
  out << j.dump(2) << "\n";
}

int RunTasks(bool json) {
  if (json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& t : tdes::Tasks()) list.push_back(tdes::ToJson(t.spec));
    std::cout << list.dump(2) << "\n";
    return 0;
  }
  std::printf("%-13s %4s %4s %9s %4s %9s %6s  %s\n", "task", "obs", "act", "physics", "dec",
              "control", "steps", "description");
  for (const auto& t : tdes::Tasks()) {
    const auto& s = t.spec;
    std::printf("%-13s %4d %4d %9.5f %4d %9.5f %6d  %s\n", s.name.c_str(), s.obs_dim,
                s.action_dim, s.physics_dt, s.decimation, s.control_dt(), s.episode_steps,
                s.description.c_str());
  }
  return 0;
}

struct PolicyArgs {
  std::string task, policy, checkpoint, json;
  bool stochastic = false, diagnose = false;
  double action_std_scale = 1.0;
  int episodes = 100;
  std::uint64_t seed = 1000000;
  bool episodes_given = false, seed_given = false;
  int threads = 0;
};

int RunPolicy(PolicyArgs a) {
  if (a.episodes <= 0) {
    throw tdes::UsageError("--episodes must be positive, got " + std::to_string(a.episodes));
  }
  if (!(a.action_std_scale >= 0.0) || !std::isfinite(a.action_std_scale) ||
      (a.action_std_scale != 1.0 && !a.stochastic)) {
    throw tdes::UsageError("--action-std-scale needs --stochastic and a finite value >= 0, got " +
                           std::to_string(a.action_std_scale));
  }
  tdes::RequireThreads(a.threads, "--threads");
  if (a.checkpoint.empty() && a.task.empty()) {
    throw tdes::UsageError("policy needs --task T (or --checkpoint F)");
  }
  std::string task_name = a.task;
  std::string policy_name = a.policy;
  int ckpt_obs_dim = 0, ckpt_action_dim = 0;
  bool curriculum = false;
  tdes::BatchPolicy policy;
  if (!a.checkpoint.empty()) {
    // the checkpoint's own policy: deterministic mean actions unless --stochastic
    const tdes::Checkpoint ckpt = tdes::LoadCheckpoint(a.checkpoint, a.task);
    // the run's own eval settings (eval.episodes, eval.seed) unless the command line says otherwise
    const nlohmann::json eval = ckpt.config.value("eval", nlohmann::json::object());
    if (!a.episodes_given) a.episodes = eval.value("episodes", a.episodes);
    if (!a.seed_given) a.seed = eval.value("seed", a.seed);
    // returns under the reward the checkpoint was trained on last (env.curriculum_env_steps)
    tdes::Config run;
    run.env.curriculum_env_steps =
        ckpt.config.value("env", nlohmann::json::object()).value("curriculum_env_steps", std::int64_t{0});
    curriculum = tdes::CurriculumActive(run, ckpt.env_steps.ppo);
    task_name = ckpt.task;
    ckpt_obs_dim = ckpt.obs_dim;
    ckpt_action_dim = ckpt.action_dim;
    policy_name = a.stochastic ? "checkpoint-stochastic" : "checkpoint";
    if (a.action_std_scale != 1.0) {
      char scale[32];
      std::snprintf(scale, sizeof scale, "-std-x%g", a.action_std_scale);
      policy_name += scale;
    }
    auto net = std::make_shared<tdes::Policy>(tdes::PolicyFromCheckpoint(ckpt));
    auto ws = std::make_shared<tdes::PolicyBuffers>();
    // action noise has its own stream, far above the eval env indices
    auto rng = std::make_shared<tdes::Rng>(a.seed, tdes::Stream::kEvalEnv, 0xFFFFFFFF00000000ull);
    const bool stochastic = a.stochastic;
    const double std_scale = a.action_std_scale;
    auto mean = std::make_shared<tdes::RowMatrix>();
    policy = [net, ws, rng, stochastic, std_scale, mean](tdes::VecEnv&, const tdes::RowMatrix& obs,
                                                         tdes::RowMatrix& actions) {
      if (stochastic) {
        net->Sample(obs, actions, *rng, *ws);
        if (std_scale != 1.0) {  // the same draws, their deviation from the mean scaled
          net->Act(obs, *mean, *ws);
          actions = *mean + std_scale * (actions - *mean);
        }
      } else {
        net->Act(obs, actions, *ws);
      }
    };
  }
  const tdes::TaskEntry& task = tdes::FindTask(task_name);
  if (!a.checkpoint.empty()) {
    if (task.spec.obs_dim != ckpt_obs_dim || task.spec.action_dim != ckpt_action_dim) {
      throw tdes::UsageError(a.checkpoint + ": policy maps " + std::to_string(ckpt_obs_dim) +
                             " observations to " + std::to_string(ckpt_action_dim) +
                             " actions, but task '" + task_name + "' has " +
                             std::to_string(task.spec.obs_dim) + " and " +
                             std::to_string(task.spec.action_dim));
    }
  } else if (a.policy == "scripted") {
    policy = tdes::ScriptedPolicy();
  } else if (a.policy == "zero") {
    policy = tdes::ZeroPolicy();
  } else {
    throw tdes::UsageError("unknown policy '" + a.policy + "' (valid: scripted, zero)");
  }
  tdes::EvalOptions options;
  options.episodes = a.episodes;
  options.seed = a.seed;
  options.threads = a.threads;
  options.diagnose = a.diagnose;
  options.curriculum = curriculum;
  tdes::EvalResult result = tdes::Evaluate(task, tdes::LoadTaskModel(task), policy, options);
  result.policy = policy_name;
  const nlohmann::json j = tdes::ToJson(result);
  if (!a.json.empty()) WriteJsonFile(a.json, j);
  std::printf("%s %s: success %.3f (any %.3f), return %.3f +- %.3f%s, %lld steps, %.0f steps/s, "
              "%lld unstable resets\n",
              result.task.c_str(), result.policy.c_str(), result.success_rate,
              result.success_any_rate, result.mean_return, result.std_return,
              result.curriculum ? " (under the reward curriculum)" : "",
              static_cast<long long>(result.env_steps), result.steps_per_second,
              static_cast<long long>(result.unstable_resets));
  if (!result.diagnostics.empty()) {
    std::printf("%-24s %12s %12s %12s %12s\n", "diagnostic", "mean", "final mean", "min", "max");
    for (const tdes::DiagnosticSummary& d : result.diagnostics) {
      std::printf("%-24s %12.5g %12.5g %12.5g %12.5g\n", d.name.c_str(), d.mean, d.final_mean,
                  d.min, d.max);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tdes-eval: list tasks, evaluate policies, compute statistics", "tdes-eval"};
  app.require_subcommand(1);
  app.fallthrough();
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");

  bool tasks_json = false;
  CLI::App* tasks = app.add_subcommand("tasks", "list every registered task");
  tasks->add_flag("--json", tasks_json, "print the task specs as JSON");

  PolicyArgs pa;
  CLI::App* policy = app.add_subcommand("policy", "evaluate a policy on a task");
  policy->add_option("--task", pa.task, "task name (see tdes-eval tasks)");
  policy->add_option("--policy", pa.policy, "scripted | zero")->default_val("scripted");
  policy->add_option("--checkpoint", pa.checkpoint, "evaluate a checkpoint's policy");
  policy->add_flag("--stochastic", pa.stochastic,
                   "with --checkpoint: sample actions from the policy's Gaussian (default: mean)");
  policy->add_option("--action-std-scale", pa.action_std_scale,
                     "with --stochastic: sample with the policy's std times this (default 1; 0 = "
                     "the mean actions): how much a policy's success depends on its noise");
  policy->add_option("--episodes", pa.episodes,
                     "number of episodes (default: the checkpoint's eval.episodes, else 100)");
  policy->add_option("--seed", pa.seed,
                     "evaluation seed (default: the checkpoint's eval.seed, else 1000000)");
  policy->add_option("--threads", pa.threads, "OpenMP threads (0 = all cores)")->default_val(0);
  policy->add_option("--json", pa.json, "write the eval JSON here");
  policy->add_flag("--diagnose", pa.diagnose,
                   "also summarize the task's diagnostics over the episodes (heights, distances, "
                   "grip, joint speeds: mean and range over all steps, mean at the final step)");

  tdes::StatsCommand sc;
  CLI::App* stats = app.add_subcommand("stats", "rliable-style statistics over a results CSV");
  stats->add_option("--results", sc.results, "CSV with task,method,seed,success_rate")->required();
  stats->add_option("--baseline", sc.options.baseline, "compare every method with this one");
  stats->add_option("--reps", sc.options.reps, "bootstrap reps")->default_val(50000);
  stats->add_option("--profile-reps", sc.options.profile_reps, "bootstrap reps of the profile")
      ->default_val(2000);
  stats->add_option("--seed", sc.options.seed, "bootstrap seed")->default_val(0);
  stats->add_option("--confidence", sc.options.confidence, "CI coverage")->default_val(0.95);
  stats->add_option("--json", sc.json, "write the stats JSON here");
  stats->add_option("--markdown", sc.markdown, "write the Markdown tables here");

  return tdes::RunApp(app, argc, argv, [&] {
    tdes::SetLogLevel(log_level);
    if (*tasks) return RunTasks(tasks_json);
    if (*stats) return tdes::RunStatsCommand(sc);
    pa.episodes_given = policy->count("--episodes") > 0;
    pa.seed_given = policy->count("--seed") > 0;
    return RunPolicy(pa);
  });
}
