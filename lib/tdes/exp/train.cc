#include "tdes/exp/train.h"

#include <spdlog/spdlog.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "tdes/core/checkpoint.h"
#include "tdes/core/error.h"
#include "tdes/core/run_folder.h"
#include "tdes/env/registry.h"
#include "tdes/eval/evaluate.h"
#include "tdes/eval/selection.h"
#include "tdes/rl/ppo.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string FirstDifference(const json& a, const json& b, const std::string& path) {
  if (a.is_object() && b.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      const std::string sub = path.empty() ? it.key() : path + "." + it.key();
      if (!b.contains(it.key())) return sub;
      const std::string d = FirstDifference(it.value(), b[it.key()], sub);
      if (!d.empty()) return d;
    }
    for (auto it = b.begin(); it != b.end(); ++it) {
      if (!a.contains(it.key())) return path.empty() ? it.key() : path + "." + it.key();
    }
    return "";
  }
  return a == b ? "" : path;
}

json MetricsLine(const PpoIterationStats& s, const HandoffTracker& h, double wall) {
  const double collect = s.collect_seconds + s.update_seconds;
  return {{"iteration", s.iteration},
          {"env_steps", s.env_steps},
          {"episodes", s.episodes},
          {"mean_return", s.mean_return},
          {"success_rate", s.success_rate},
          {"episode_length", s.mean_length},
          {"rolling_success", h.rolling_success()},
          {"policy_loss", s.policy_loss},
          {"value_loss", s.value_loss},
          {"entropy", s.entropy},
          {"approx_kl", s.approx_kl},
          {"clip_fraction", s.clip_fraction},
          {"explained_variance", s.explained_variance},
          {"learning_rate", s.learning_rate},
          {"entropy_coef", s.entropy_coef},
          {"curriculum", s.curriculum},
          {"action_std", s.action_std},
          {"grad_norm", s.grad_norm},
          {"steps_per_second", 0.0},
          {"collect_seconds", s.collect_seconds},
          {"physics_seconds", s.physics_seconds},
          {"inference_seconds", s.inference_seconds},
          {"update_seconds", s.update_seconds},
          {"iteration_seconds", collect},
          {"unstable_resets", s.unstable_resets},
          {"wall_seconds", wall}};
}

std::string Fixed(double x, int digits) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, x);
  return buf;
}

std::string Duration(double s) {
  if (!std::isfinite(s) || s < 0) return "-";
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

}  // namespace

std::string ResumeIncompatibility(const Config& stored, const Config& requested) {
  json a = ConfigToJson(stored), b = ConfigToJson(requested);
  for (const char* free_key : {"budget", "threads", "es", "eval"}) {
    a.erase(free_key);
    b.erase(free_key);
  }
  // how often to checkpoint or evaluate, and which evaluated policy final.ckpt keeps, do not
  // change what PPO learns
  for (const char* free_key : {"checkpoint_every", "eval_every", "select"}) {
    a["ppo"].erase(free_key);
    b["ppo"].erase(free_key);
  }
  return FirstDifference(a, b, "");
}

RunFolderRequest TrainFolderRequest(const TrainOptions& o) {
  RunFolderRequest r;
  r.out = o.out;
  r.kind = RunKind::kTrain;
  r.resume = o.resume;
  r.force = o.force;
  return r;
}

TrainResult RunTraining(const TrainOptions& o) {
  const Config& cfg = o.config;
  const RunFolderRequest folder_request = TrainFolderRequest(o);
  CheckRunFolder(folder_request);
  const fs::path ckpt_dir = o.out / "checkpoints";
  const fs::path latest = ckpt_dir / "latest.ckpt";

  // validate the budget before creating anything
  HandoffTracker tracker(cfg.budget);
  const std::int64_t batch = static_cast<std::int64_t>(cfg.env.num_envs) * cfg.ppo.steps_per_env;
  if (tracker.ppo_budget() < batch) {
    throw UsageError("budget.total_env_steps = " + std::to_string(cfg.budget.total_env_steps) +
                     " leaves PPO " + std::to_string(tracker.ppo_budget()) +
                     " env steps, less than one iteration (env.num_envs x ppo.steps_per_env = " +
                     std::to_string(batch) + ")");
  }
  if (cfg.budget.handoff.enabled && cfg.budget.handoff.eval_success_rate > 0.0 &&
      cfg.ppo.eval_every == 0) {
    throw UsageError(
        "budget.handoff.eval_success_rate = " + Fixed(cfg.budget.handoff.eval_success_rate, 3) +
        " needs the periodic evaluation it reads: set ppo.eval_every > 0");
  }
  if (cfg.budget.handoff.enabled && cfg.budget.handoff.plateau_env_steps > 0 &&
      cfg.ppo.eval_every == 0) {
    throw UsageError("budget.handoff.plateau_env_steps = " +
                     std::to_string(cfg.budget.handoff.plateau_env_steps) +
                     " needs the periodic evaluation it reads: set ppo.eval_every > 0");
  }
  Checkpoint resume_from;
  if (o.resume) {
    resume_from = LoadCheckpoint(latest, cfg.task);
    RequireResumableBuild(resume_from, "--resume: " + latest.string());
    if (resume_from.lineage.stage != "ppo") {
      throw UsageError("--resume: " + latest.string() + " is a '" + resume_from.lineage.stage +
                       "' checkpoint, not a PPO one: resume a tdes-refine run with tdes-refine");
    }
    const Config stored = ConfigFromJson(resume_from.config, latest.string() + " (stored config)");
    const std::string diff = ResumeIncompatibility(stored, cfg);
    if (!diff.empty()) {
      throw UsageError("--resume: the config differs from the run's in '" + diff +
                       "' (only budget.*, threads, es.*, eval.*, ppo.checkpoint_every, "
                       "ppo.eval_every and ppo.select may change)");
    }
    // another thread count is fine: envs draw from their own streams and every reduction runs in
    // a fixed chunk order, so results do not depend on it (test
    // RunTraining.ThreadCountDoesNotChangeTheResult)
  }

  // everything the run needs is built and validated before its folder is touched
  PpoTrainer trainer(cfg, cfg.threads, tracker.ppo_budget());
  const bool select_best = cfg.ppo.select == "best_validation";
  ValidationBest best;  // with select_best: the best periodic evaluation, saved as best.ckpt
  MetricsPrefix metrics_prefix;
  if (o.resume) {
    trainer.Restore(resume_from);
    if (resume_from.state.contains("handoff")) tracker.FromJson(resume_from.state["handoff"]);
    if (select_best)
      best = ValidationBest::FromJson(resume_from.state.value("select", json(nullptr)));
    metrics_prefix =
        ReadMetricsPrefix(o.out / "metrics.jsonl", "iteration", trainer.iteration() + 1);
  }
  // periodic mean-action evaluation on the validation episodes: in metrics.jsonl, never counted
  const TaskEntry& task = FindTask(cfg.task);
  const SharedModel eval_model = cfg.ppo.eval_every > 0 ? LoadTaskModel(task) : nullptr;
  EvalOptions eval_options = ValidationEvalOptions(cfg);
  const auto evaluate = [&] {
    eval_options.curriculum =
        trainer.curriculum();  // the return of the reward a refiner would rank
    return EvaluateMeanActions(task, eval_model, trainer.policy(), eval_options);
  };

  RunFolder folder(folder_request, cfg);
  RunLogFile log_file(o.out / "train.log");
  double wall_offset = 0.0;
  if (o.resume) {
    WriteFileAtomic(o.out / "metrics.jsonl", metrics_prefix.text);
    wall_offset = metrics_prefix.wall_seconds;
    spdlog::info("resumed {} at iteration {} ({} env steps)", latest.string(), trainer.iteration(),
                 trainer.env_steps());
  } else {
    spdlog::info(
        "training {} seed {} in {}: {} envs x {} steps per iteration, PPO budget {} of {} env "
        "steps",
        cfg.task, cfg.seed, o.out.string(), cfg.env.num_envs, cfg.ppo.steps_per_env,
        tracker.ppo_budget(), cfg.budget.total_env_steps);
  }
  std::ofstream metrics(o.out / "metrics.jsonl", std::ios::app);
  if (!metrics) throw RuntimeError("cannot open " + (o.out / "metrics.jsonl").string());
  folder.Started();

  const auto save = [&](const fs::path& path) {
    Checkpoint c;
    trainer.WriteCheckpoint(c);
    c.state["handoff"] = tracker.ToJson();
    if (select_best) c.state["select"] = best.ToJson();
    SaveCheckpoint(c, path);
  };
  // a run that starts from a trained policy (the PPO-only arm resuming at the handoff) lets that
  // policy compete for selection, as ES's generation-0 center does
  if (select_best && best.empty() && trainer.iteration() > 0) {
    const EvalResult e = evaluate();
    spdlog::info("iteration {} policy: eval success {} return {}", trainer.iteration(),
                 Fixed(e.success_rate, 3), Fixed(e.mean_return, 3));
    if (best.Offer(e.success_rate, e.mean_return, trainer.iteration()))
      save(ckpt_dir / "best.ckpt");
  }

  const auto start = Clock::now();
  auto last_print = start;
  const std::int64_t start_steps = trainer.env_steps();
  TrainResult result;
  StopReason reason = StopReason::kNone;
  while ((reason = tracker.Check(trainer.env_steps(), batch)) == StopReason::kNone) {
    const auto t_iter = Clock::now();
    const PpoIterationStats s = trainer.Iterate();
    tracker.Observe(trainer.last_episodes());
    const double iter_seconds = std::chrono::duration<double>(Clock::now() - t_iter).count();
    const double wall = wall_offset + std::chrono::duration<double>(Clock::now() - start).count();
    json line = MetricsLine(s, tracker, wall);
    line["steps_per_second"] = iter_seconds > 0.0 ? static_cast<double>(batch) / iter_seconds : 0.0;
    line["iteration_seconds"] = iter_seconds;
    std::string eval_note;
    if (cfg.ppo.eval_every > 0 && s.iteration % cfg.ppo.eval_every == 0) {
      const EvalResult e = evaluate();
      line["eval_success"] = e.success_rate;
      line["eval_return"] = e.mean_return;
      line["eval_seconds"] = e.wall_seconds;
      tracker.ObserveEval(e.success_rate, trainer.env_steps(), eval_options.episodes);
      eval_note = "  eval " + Fixed(e.success_rate, 2);
      if (select_best && best.Offer(e.success_rate, e.mean_return, s.iteration)) {
        save(ckpt_dir / "best.ckpt");
      }
    }
    metrics << line.dump() << "\n";
    metrics.flush();
    if (!metrics) {
      throw RuntimeError("cannot write " + (o.out / "metrics.jsonl").string() + ": " +
                         std::strerror(errno));
    }

    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    const double rate =
        elapsed > 0.0 ? static_cast<double>(trainer.env_steps() - start_steps) / elapsed : 0.0;
    const double eta =
        rate > 0.0 ? static_cast<double>(tracker.ppo_budget() - trainer.env_steps()) / rate : NAN;
    char msg[256];
    std::snprintf(msg, sizeof(msg),
                  "it %lld  steps %lld/%lld  %.0f steps/s  return %s  success %s (rolling %s)  "
                  "lr %.2e  std %.3f  eta %s%s",
                  static_cast<long long>(s.iteration), static_cast<long long>(s.env_steps),
                  static_cast<long long>(tracker.ppo_budget()), rate,
                  Fixed(s.mean_return, 3).c_str(), Fixed(s.success_rate, 2).c_str(),
                  Fixed(tracker.rolling_success(), 2).c_str(), s.learning_rate, s.action_std,
                  Duration(eta).c_str(), eval_note.c_str());
    if (o.progress_line) {
      std::fprintf(stdout, "\r%-150s", msg);
      std::fflush(stdout);
    } else if (std::chrono::duration<double>(Clock::now() - last_print).count() >=
                   o.log_every_seconds ||
               s.iteration == 1 || !eval_note.empty()) {
      spdlog::info("{}", msg);
      last_print = Clock::now();
    }

    const bool due = cfg.ppo.checkpoint_every > 0 && s.iteration % cfg.ppo.checkpoint_every == 0;
    const bool stop = o.stop_requested && o.stop_requested();
    if (due || stop) save(latest);
    if (stop) {
      if (o.progress_line) std::fprintf(stdout, "\n");
      spdlog::warn("interrupted after iteration {}: wrote {}", s.iteration, latest.string());
      result.interrupted = true;
      result.iterations = trainer.iteration();
      result.ppo_env_steps = trainer.env_steps();
      result.rolling_success = tracker.rolling_success();
      result.checkpoint = latest;
      return result;
    }
  }
  if (o.progress_line) std::fprintf(stdout, "\n");

  save(latest);
  // final.ckpt: the last iterate, or with ppo.select = best_validation the best evaluated one
  const bool selected = select_best && !best.empty();
  fs::copy_file(selected ? ckpt_dir / "best.ckpt" : latest, ckpt_dir / "final.ckpt",
                fs::copy_options::overwrite_existing);
  result.checkpoint = ckpt_dir / "final.ckpt";
  if (IsHandoff(reason)) {
    fs::copy_file(latest, ckpt_dir / "handoff.ckpt", fs::copy_options::overwrite_existing);
    result.checkpoint = ckpt_dir / "handoff.ckpt";
  }
  result.reason = reason;
  result.iterations = trainer.iteration();
  result.ppo_env_steps = trainer.env_steps();
  result.rolling_success = tracker.rolling_success();

  const double wall = wall_offset + std::chrono::duration<double>(Clock::now() - start).count();
  const json summary = {
      {"task", cfg.task},
      {"seed", cfg.seed},
      {"method", "ppo"},
      {"stop_reason", StopReasonName(reason)},
      {"handoff",
       {{"enabled", cfg.budget.handoff.enabled},
        {"fired", IsHandoff(reason)},
        {"criterion", IsHandoff(reason) ? json(StopReasonName(reason)) : json(nullptr)}}},
      {"iterations", result.iterations},
      {"ppo_env_steps", result.ppo_env_steps},
      {"ppo_budget_env_steps", tracker.ppo_budget()},
      {"total_env_steps", cfg.budget.total_env_steps},
      {"remaining_env_steps", cfg.budget.total_env_steps - result.ppo_env_steps},
      {"rolling_success", result.rolling_success},
      {"rolling_return", tracker.rolling_return()},
      {"eval_success", tracker.eval_success()},
      {"select",
       {{"rule", cfg.ppo.select},
        {"iteration", selected ? json(best.at()) : json(trainer.iteration())},
        {"validation_success", selected ? json(best.success()) : json(nullptr)}}},
      {"window_episodes", tracker.window_fill()},
      {"wall_seconds", wall},
      {"checkpoint", fs::relative(result.checkpoint, o.out).string()},
      {"source_revision", TDES_SOURCE_REVISION},
  };
  WriteFileAtomic(o.out / "summary.json", summary.dump(2) + "\n");
  spdlog::info("PPO stopped ({}) after {} iterations, {} env steps, rolling success {}: {}",
               StopReasonName(reason), result.iterations, result.ppo_env_steps,
               Fixed(result.rolling_success, 3), result.checkpoint.string());
  return result;
}

}  // namespace tdes
