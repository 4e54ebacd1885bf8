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
#include "tdes/core/files.h"
#include "tdes/core/run_folder.h"
#include "tdes/env/registry.h"
#include "tdes/eval/evaluate.h"
#include "tdes/eval/selection.h"
#include "tdes/exp/run_config.h"
#include "tdes/exp/run_driver.h"
#include "tdes/rl/ppo.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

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
  // how often to checkpoint or evaluate, and which evaluated policy final.ckpt keeps, do not
  // change what PPO learns
  return ConfigDifference(stored, requested,
                          {"budget", "threads", "tensorboard", "es", "eval", "ppo.checkpoint_every",
                           "ppo.eval_every", "ppo.select"});
}

RunFolderRequest TrainFolderRequest(const TrainOptions& o) {
  RunFolderRequest r;
  r.out = o.out;
  r.kind = RunKind::kTrain;
  r.resume = o.resume;
  r.force = o.force;
  return r;
}

namespace {

// the budget and the handoff criteria, before anything is created
void CheckTrainBudget(const Config& cfg, const HandoffTracker& tracker, std::int64_t batch) {
  if (tracker.ppo_budget() < batch) {
    throw UsageError("budget.total_env_steps = " + std::to_string(cfg.budget.total_env_steps) +
                     " leaves PPO " + std::to_string(tracker.ppo_budget()) +
                     " env steps, less than one iteration (env.num_envs x ppo.steps_per_env = " +
                     std::to_string(batch) + ")");
  }
  const HandoffConfig& h = cfg.budget.handoff;
  if (h.enabled && h.eval_success_rate > 0.0 && cfg.ppo.eval_every == 0) {
    throw UsageError("budget.handoff.eval_success_rate = " + Fixed(h.eval_success_rate, 3) +
                     " needs the periodic evaluation it reads: set ppo.eval_every > 0");
  }
  if (h.enabled && h.plateau_env_steps > 0 && cfg.ppo.eval_every == 0) {
    throw UsageError("budget.handoff.plateau_env_steps = " + std::to_string(h.plateau_env_steps) +
                     " needs the periodic evaluation it reads: set ppo.eval_every > 0");
  }
}

// a resumed run's budget must still hold what the run has spent
void CheckResumedBudget(const Config& cfg, const HandoffTracker& tracker, std::int64_t spent) {
  if (tracker.ppo_budget() < spent) {
    throw UsageError(
        "--resume: budget.total_env_steps = " + std::to_string(cfg.budget.total_env_steps) +
        " leaves PPO " + std::to_string(tracker.ppo_budget()) + " env steps, fewer than the " +
        std::to_string(spent) + " the run has already spent");
  }
}

// A resumed run's latest.ckpt, checked against the requested config, and whether the policy it
// starts from competes for selection (ppo.select = best_validation, nothing selected yet).
struct TrainResume {
  Checkpoint checkpoint;
  bool starting_policy_competes = false;
};

// The starting policy competes where the stored run did not select (selection starts at the
// resume) or had stopped, at its handoff or budget (the resumed run goes on from the stored run's
// end, as the PPO-only arm goes on from the handoff whose policy ES's generation-0 center is). A
// selecting run resumed after an interruption keeps its own candidates: uninterrupted, it never
// evaluated the policy it was interrupted at.
bool StartingPolicyCompetes(const Checkpoint& c, const Config& stored) {
  if (stored.ppo.select != "best_validation") return true;
  HandoffTracker stored_tracker(stored.budget);
  if (c.state.contains("handoff")) stored_tracker.FromJson(c.state["handoff"]);
  const std::int64_t batch =
      static_cast<std::int64_t>(stored.env.num_envs) * stored.ppo.steps_per_env;
  return stored_tracker.Check(c.env_steps.ppo, batch) != StopReason::kNone;
}

TrainResume LoadTrainResume(const fs::path& latest, const Config& cfg) {
  Checkpoint c = LoadCheckpoint(latest, cfg.task);
  RequireResumableBuild(c, "--resume: " + latest.string());
  if (c.lineage.stage != "ppo") {
    throw UsageError("--resume: " + latest.string() + " is a '" + c.lineage.stage +
                     "' checkpoint, not a PPO one: resume a tdes-refine run with tdes-refine");
  }
  const Config stored =
      ConfigFromJson(c.config, latest.string() + " (stored config)", CheckRunConfig);
  const std::string diff = ResumeIncompatibility(stored, cfg);
  if (!diff.empty()) {
    throw UsageError("--resume: the config differs from the run's in '" + diff +
                     "' (only budget.*, threads, tensorboard, es.*, eval.*, ppo.checkpoint_every, "
                     "ppo.eval_every and ppo.select may change)");
  }
  // another thread count is fine: envs draw from their own streams and every reduction runs in
  // a fixed chunk order, so results do not depend on it (test
  // RunTraining.ThreadCountDoesNotChangeTheResult)
  const bool competes = StartingPolicyCompetes(c, stored);
  return {std::move(c), competes};
}

std::string ProgressMessage(const PpoIterationStats& s, const HandoffTracker& tracker, double rate,
                            const std::string& eval_note) {
  const double eta =
      rate > 0.0 ? static_cast<double>(tracker.ppo_budget() - s.env_steps) / rate : NAN;
  char msg[256];
  std::snprintf(msg, sizeof(msg),
                "it %lld  steps %lld/%lld  %.0f steps/s  return %s  success %s (rolling %s)  "
                "lr %.2e  std %.3f  eta %s%s",
                static_cast<long long>(s.iteration), static_cast<long long>(s.env_steps),
                static_cast<long long>(tracker.ppo_budget()), rate, Fixed(s.mean_return, 3).c_str(),
                Fixed(s.success_rate, 2).c_str(), Fixed(tracker.rolling_success(), 2).c_str(),
                s.learning_rate, s.action_std, Duration(eta).c_str(), eval_note.c_str());
  return msg;
}

json TrainSummary(const Config& cfg, const HandoffTracker& tracker, const TrainResult& result,
                  const ValidationBest* selected, double wall, const fs::path& out) {
  const StopReason reason = result.reason;
  return {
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
        {"iteration", selected ? json(selected->at()) : json(result.iterations)},
        {"validation_success", selected ? json(selected->success()) : json(nullptr)}}},
      {"window_episodes", tracker.window_fill()},
      {"wall_seconds", wall},
      {"checkpoint", fs::relative(result.checkpoint, out).string()},
      {"source_revision", TDES_SOURCE_REVISION},
  };
}

// A PPO run between its setup and its summary: the trainer, the handoff tracker, the periodic
// evaluations and the selection of the best one.
class TrainingRun {
 public:
  TrainingRun(const Config& cfg, HandoffTracker& tracker, PpoTrainer& trainer, RunDriver& driver)
      : cfg_(cfg),
        tracker_(tracker),
        trainer_(trainer),
        driver_(driver),
        select_best_(cfg_.ppo.select == "best_validation"),
        task_(FindTask(cfg_.task)),
        eval_model_(cfg_.ppo.eval_every > 0 ? LoadTaskModel(task_) : nullptr),
        eval_options_(ValidationEvalOptions(cfg_)) {}

  void Restore(const TrainResume& r) {
    const Checkpoint& c = r.checkpoint;
    trainer_.Restore(c);
    if (c.state.contains("handoff")) tracker_.FromJson(c.state["handoff"]);
    if (select_best_) best_ = ValidationBest::FromJson(c.state.value("select", json(nullptr)));
    starting_policy_competes_ = r.starting_policy_competes;
  }

  void Save(const fs::path& path) {
    Checkpoint c;
    trainer_.WriteCheckpoint(c);
    c.state["handoff"] = tracker_.ToJson();
    if (select_best_) c.state["select"] = best_.ToJson();
    driver_.SaveCheckpoint(c, path);
  }

  // periodic mean-action evaluation on the validation episodes: in metrics.jsonl, never counted
  EvalResult Evaluate() {
    eval_options_.curriculum = trainer_.curriculum();  // the reward a refiner would rank
    return EvaluateMeanActions(task_, eval_model_, trainer_.policy(), eval_options_);
  }

  // a resumed run whose starting policy competes (StartingPolicyCompetes: the PPO-only arm
  // resuming at the handoff) offers it for selection, as ES offers its generation-0 center
  void OfferStartingPolicy() {
    if (!select_best_ || !best_.empty() || !starting_policy_competes_) return;
    const EvalResult e = Evaluate();
    spdlog::info("iteration {} policy: eval success {} return {}", trainer_.iteration(),
                 Fixed(e.success_rate, 3), Fixed(e.mean_return, 3));
    if (best_.Offer(e.success_rate, e.mean_return, trainer_.iteration())) Save(driver_.best());
  }

  // one PPO iteration with its metrics line, progress and checkpoint; false: stop requested
  bool Iterate(std::int64_t batch, std::int64_t start_steps) {
    const auto t_iter = Clock::now();
    const PpoIterationStats s = trainer_.Iterate();
    if (!trainer_.net().AllFinite()) driver_.StopNonFinite(s.iteration);
    tracker_.Observe(trainer_.last_episodes());
    const double iter_seconds = std::chrono::duration<double>(Clock::now() - t_iter).count();
    json line = MetricsLine(s, tracker_, driver_.wall_seconds());
    line["steps_per_second"] = iter_seconds > 0.0 ? static_cast<double>(batch) / iter_seconds : 0.0;
    line["iteration_seconds"] = iter_seconds;
    std::string eval_note;
    if (cfg_.ppo.eval_every > 0 && s.iteration % cfg_.ppo.eval_every == 0) {
      const EvalResult e = Evaluate();
      line["eval_success"] = e.success_rate;
      line["eval_return"] = e.mean_return;
      line["eval_seconds"] = e.wall_seconds;
      tracker_.ObserveEval(e.success_rate, trainer_.env_steps(), eval_options_.episodes);
      eval_note = "  eval " + Fixed(e.success_rate, 2);
      if (select_best_ && best_.Offer(e.success_rate, e.mean_return, s.iteration)) {
        Save(driver_.best());
      }
    }
    driver_.WriteMetrics(line);
    const double elapsed = driver_.elapsed_seconds();
    const double rate =
        elapsed > 0.0 ? static_cast<double>(trainer_.env_steps() - start_steps) / elapsed : 0.0;
    driver_.Progress(ProgressMessage(s, tracker_, rate, eval_note),
                     s.iteration == 1 || !eval_note.empty());
    const bool due = cfg_.ppo.checkpoint_every > 0 && s.iteration % cfg_.ppo.checkpoint_every == 0;
    const bool stop = driver_.StopRequested() != 0;
    if (due || stop) Save(driver_.latest());
    return !stop;
  }

  // with ppo.select = best_validation and an evaluation made: the best one
  const ValidationBest* selected() const {
    return select_best_ && !best_.empty() ? &best_ : nullptr;
  }

 private:
  const Config& cfg_;
  HandoffTracker& tracker_;
  PpoTrainer& trainer_;
  RunDriver& driver_;
  const bool select_best_;
  bool starting_policy_competes_ = false;  // set by Restore
  ValidationBest best_;  // with select_best_: the best periodic evaluation, saved as best.ckpt
  const TaskEntry& task_;
  const SharedModel eval_model_;
  EvalOptions eval_options_;
};

}  // namespace

TrainResult RunTraining(const TrainOptions& options) {
  TrainOptions o = options;
  // a run folder with no checkpoint yet starts over, with --resume or without
  if (CheckRunFolder(TrainFolderRequest(o)) == RunFolderPlan::kRestart) o.resume = false;
  const Config& cfg = o.config;
  RunDriver driver({TrainFolderRequest(o), "train.log", "iteration", o.stop_requested,
                    o.progress_line, o.log_every_seconds, true});
  HandoffTracker tracker(cfg.budget);
  const std::int64_t batch = static_cast<std::int64_t>(cfg.env.num_envs) * cfg.ppo.steps_per_env;
  CheckTrainBudget(cfg, tracker, batch);
  const TrainResume resume_from = o.resume ? LoadTrainResume(driver.latest(), cfg) : TrainResume{};
  if (o.resume) CheckResumedBudget(cfg, tracker, resume_from.checkpoint.env_steps.ppo);

  // everything the run needs is built and validated before its folder is touched
  PpoTrainer trainer(cfg, cfg.threads, tracker.ppo_budget());
  TrainingRun run(cfg, tracker, trainer, driver);
  if (o.resume) {
    run.Restore(resume_from);
    driver.ReadResumedMetrics(1, trainer.iteration() + 1);
  }
  driver.Open(cfg);
  if (o.resume) {
    spdlog::info("resumed {} at iteration {} ({} env steps)", driver.latest().string(),
                 trainer.iteration(), trainer.env_steps());
  } else {
    spdlog::info(
        "training {} seed {} in {}: {} envs x {} steps per iteration, PPO budget {} of {} env "
        "steps",
        cfg.task, cfg.seed, o.out.string(), cfg.env.num_envs, cfg.ppo.steps_per_env,
        tracker.ppo_budget(), cfg.budget.total_env_steps);
  }
  run.OfferStartingPolicy();

  driver.StartClock();
  const std::int64_t start_steps = trainer.env_steps();
  TrainResult result;
  StopReason reason = StopReason::kNone;
  while ((reason = tracker.Check(trainer.env_steps(), batch)) == StopReason::kNone) {
    if (!run.Iterate(batch, start_steps)) {
      driver.EndProgress();
      driver.LogInterrupted(trainer.iteration());
      result.interrupted = true;
      result.iterations = trainer.iteration();
      result.ppo_env_steps = trainer.env_steps();
      result.rolling_success = tracker.rolling_success();
      result.checkpoint = driver.latest();
      return result;
    }
  }
  driver.EndProgress();

  run.Save(driver.latest());
  // final.ckpt: the last iterate, or with ppo.select = best_validation the best evaluated one
  result.checkpoint = driver.WriteFinal(run.selected() != nullptr);
  if (IsHandoff(reason)) {
    result.checkpoint = driver.CopyCheckpoint(driver.latest(), "handoff.ckpt");
  }
  result.reason = reason;
  result.iterations = trainer.iteration();
  result.ppo_env_steps = trainer.env_steps();
  result.rolling_success = tracker.rolling_success();
  driver.WriteSummary(
      TrainSummary(cfg, tracker, result, run.selected(), driver.wall_seconds(), o.out));
  spdlog::info("PPO stopped ({}) after {} iterations, {} env steps, rolling success {}: {}",
               StopReasonName(reason), result.iterations, result.ppo_env_steps,
               Fixed(result.rolling_success, 3), result.checkpoint.string());
  return result;
}

}  // namespace tdes
