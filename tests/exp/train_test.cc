#include "tdes/exp/train.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "process_temp_dir.h"
#include "tdes/core/checkpoint.h"
#include "tdes/core/error.h"
#include "tdes/env/registry.h"
#include "tdes/env/task_config.h"
#include "tdes/eval/evaluate.h"
#include "tdes/nn/policy.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

Config Tiny(std::int64_t total = 8 * 24 * 6) {
  Config c = ParseConfig("task: reach\n", "test", {}, CheckTaskConfig);
  c.threads = 2;
  c.env.num_envs = 8;
  c.budget.total_env_steps = total;
  c.budget.handoff.enabled = false;
  c.ppo.epochs = 2;
  c.ppo.minibatches = 2;
  c.ppo.actor.hidden = {16};
  c.ppo.critic.hidden = {16};
  c.ppo.checkpoint_every = 2;
  c.seed = 5;
  return c;
}

fs::path Fresh(const std::string& name) {
  const fs::path p = ProcessTempDir("tdes_train_test_") / name;
  fs::remove_all(p);
  return p;
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<nlohmann::json> Metrics(const fs::path& run) {
  std::ifstream in(run / "metrics.jsonl");
  std::vector<nlohmann::json> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  return lines;
}

TrainResult Train(const Config& c, const fs::path& out, bool resume = false, int stop_after = -1) {
  TrainOptions o;
  o.config = c;
  o.out = out;
  o.resume = resume;
  o.log_every_seconds = 1e9;
  if (stop_after > 0) {
    o.stop_requested = [count = 0, stop_after]() mutable { return ++count >= stop_after; };
  }
  return RunTraining(o);
}

TEST(RunTraining, WritesTheRunFolder) {
  const fs::path out = Fresh("folder");
  const TrainResult r = Train(Tiny(), out);
  EXPECT_EQ(r.reason, StopReason::kBudget);
  EXPECT_EQ(r.iterations, 6);
  EXPECT_EQ(r.ppo_env_steps, 8 * 24 * 6);
  for (const char* f : {"config.yaml", "metrics.jsonl", "summary.json", "train.log",
                        "checkpoints/latest.ckpt", "checkpoints/final.ckpt"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_FALSE(fs::exists(out / "checkpoints/handoff.ckpt"));
  const auto lines = Metrics(out);
  ASSERT_EQ(lines.size(), 6u);
  for (const char* key :
       {"iteration", "env_steps", "mean_return", "success_rate", "episode_length", "policy_loss",
        "value_loss", "entropy", "approx_kl", "clip_fraction", "explained_variance",
        "learning_rate", "action_std", "steps_per_second", "wall_seconds"}) {
    EXPECT_TRUE(lines.back().contains(key)) << key;
  }
  EXPECT_EQ(lines.back()["env_steps"], 8 * 24 * 6);
  std::ifstream s(out / "summary.json");
  const auto summary = nlohmann::json::parse(s);
  EXPECT_EQ(summary["stop_reason"], "budget");
  EXPECT_EQ(summary["handoff"]["fired"], false);
  EXPECT_EQ(summary["ppo_env_steps"], 8 * 24 * 6);
  // the resolved config reloads to the same values
  EXPECT_EQ(ConfigToJson(LoadConfig(out / "config.yaml", {}, CheckTaskConfig)),
            ConfigToJson(Tiny()));
  const Checkpoint c = LoadCheckpoint(out / "checkpoints/final.ckpt", "reach");
  EXPECT_EQ(c.schedule.iteration, 6);
  EXPECT_EQ(c.lineage.method, "ppo");
  EXPECT_EQ(c.config, ConfigToJson(Tiny()));
}

TEST(RunTraining, ExistingFolderNeedsResumeOrForce) {
  const fs::path out = Fresh("exists");
  fs::create_directories(out);
  std::ofstream(out / "something") << "x";
  EXPECT_THROW(Train(Tiny(), out), UsageError);
  EXPECT_THROW(Train(Tiny(), out, /*resume=*/true), UsageError);  // nothing to resume
  TrainOptions o;
  o.config = Tiny();
  o.out = out;
  o.force = true;
  o.log_every_seconds = 1e9;
  // force replaces only a run folder: never a folder of other files
  EXPECT_THROW(RunTraining(o), UsageError);
  EXPECT_TRUE(fs::exists(out / "something"));
  fs::remove(out / "something");
  Train(Tiny(), out);
  // nor a run folder holding a file its run did not write
  std::ofstream(out / "something") << "x";
  EXPECT_THROW(RunTraining(o), UsageError);
  EXPECT_TRUE(fs::exists(out / "something"));
  fs::remove(out / "something");
  const auto old_config = fs::last_write_time(out / "config.yaml");
  RunTraining(o);
  EXPECT_NE(fs::last_write_time(out / "config.yaml"), old_config);
  EXPECT_TRUE(fs::exists(out / "checkpoints" / "final.ckpt"));
}

TEST(RunTraining, BudgetBelowOneIterationIsAUsageError) {
  EXPECT_THROW(Train(Tiny(100), Fresh("small")), UsageError);
  EXPECT_FALSE(fs::exists(Fresh("small")));
}

TEST(RunTraining, InterruptedAndResumedEqualsUninterrupted) {
  const fs::path a = Fresh("straight"), b = Fresh("interrupted");
  Train(Tiny(), a);
  // stop after iteration 3 (between checkpoints), then resume to the end
  const TrainResult stopped = Train(Tiny(), b, false, 3);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_EQ(stopped.iterations, 3);
  const TrainResult resumed = Train(Tiny(), b, /*resume=*/true);
  EXPECT_EQ(resumed.iterations, 6);
  EXPECT_EQ(Bytes(a / "checkpoints/final.ckpt"), Bytes(b / "checkpoints/final.ckpt"));
  const auto la = Metrics(a), lb = Metrics(b);
  ASSERT_EQ(la.size(), lb.size());
  for (std::size_t i = 0; i < la.size(); ++i) {
    EXPECT_EQ(la[i]["mean_return"], lb[i]["mean_return"]) << i;
    EXPECT_EQ(la[i]["policy_loss"], lb[i]["policy_loss"]) << i;
  }
}

TEST(RunTraining, ResumeRefusesACheckpointOfAnotherInstructionSet) {
  const fs::path out = Fresh("isa");
  Train(Tiny(), out, false, 3);
  const fs::path latest = out / "checkpoints/latest.ckpt";
  Checkpoint c = LoadCheckpoint(latest);
  c.build_isa = "x86_64 sse4.2";  // as if written by a build for an older CPU
  SaveCheckpoint(c, latest);
  const std::string before = Bytes(out / "metrics.jsonl");
  try {
    Train(Tiny(), out, /*resume=*/true);
    FAIL() << "resumed across instruction sets";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("'x86_64 sse4.2'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Bytes(out / "metrics.jsonl"), before);  // nothing written
}

TEST(RunTraining, SameSeedGivesIdenticalCheckpoints) {
  const fs::path a = Fresh("same_a"), b = Fresh("same_b");
  Train(Tiny(), a);
  Train(Tiny(), b);
  EXPECT_EQ(Bytes(a / "checkpoints/final.ckpt"), Bytes(b / "checkpoints/final.ckpt"));
}

// the checkpoint with the thread count it was written under set to `threads`, as bytes
std::string CheckpointAtThreads(const fs::path& file, int threads) {
  Checkpoint c = LoadCheckpoint(file);
  c.config["threads"] = threads;
  const fs::path copy = file.parent_path() / "normalized.ckpt";
  SaveCheckpoint(c, copy);
  return Bytes(copy);
}

TEST(RunTraining, ThreadCountDoesNotChangeTheResult) {
  // 24 envs x 24 steps in one minibatch: three loss chunks and 12 envs per thread, so both the
  // rollout and the update really run in parallel at 2 threads
  Config c = Tiny(24 * 24 * 4);
  c.env.num_envs = 24;
  c.ppo.minibatches = 1;
  Config one = c, two = c;
  one.threads = 1;
  two.threads = 2;
  const fs::path a = Fresh("threads1"), b = Fresh("threads2"), r = Fresh("threads1then2");
  Train(one, a);
  Train(two, b);
  Train(one, r, false, 2);  // interrupted after iteration 2, resumed at the other thread count
  Train(two, r, /*resume=*/true);
  const std::string reference = CheckpointAtThreads(a / "checkpoints/final.ckpt", 2);
  EXPECT_EQ(CheckpointAtThreads(b / "checkpoints/final.ckpt", 2), reference);
  EXPECT_EQ(CheckpointAtThreads(r / "checkpoints/final.ckpt", 2), reference);
  const auto la = Metrics(a), lb = Metrics(b), lr = Metrics(r);
  ASSERT_EQ(la.size(), 4u);
  ASSERT_EQ(lb.size(), 4u);
  ASSERT_EQ(lr.size(), 4u);
  for (std::size_t i = 0; i < la.size(); ++i) {
    for (const char* key :
         {"mean_return", "policy_loss", "value_loss", "approx_kl", "action_std"}) {
      EXPECT_EQ(la[i][key], lb[i][key]) << key << " at " << i;
      EXPECT_EQ(la[i][key], lr[i][key]) << key << " at " << i;
    }
  }
}

TEST(RunTraining, ResumeWithALargerBudgetContinues) {
  const fs::path out = Fresh("extend");
  Train(Tiny(), out);
  Config more = Tiny(8 * 24 * 8);
  const TrainResult r = Train(more, out, /*resume=*/true);
  EXPECT_EQ(r.iterations, 8);
  EXPECT_EQ(Metrics(out).size(), 8u);
  Config changed = Tiny(8 * 24 * 10);
  changed.ppo.clip = 0.3;
  try {
    Train(changed, out, true);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("'ppo.clip'"), std::string::npos) << e.what();
  }
}

TEST(RunTraining, MaxFractionHandoffWritesHandoffCheckpoint) {
  Config c = Tiny(8 * 24 * 10);
  c.budget.handoff.enabled = true;
  c.budget.handoff.success_rate = 0.0;
  c.budget.handoff.max_fraction = 0.5;  // 960 steps = 5 iterations
  const fs::path out = Fresh("handoff");
  const TrainResult r = Train(c, out);
  EXPECT_EQ(r.reason, StopReason::kMaxFraction);
  EXPECT_EQ(r.ppo_env_steps, 8 * 24 * 5);
  EXPECT_TRUE(fs::exists(out / "checkpoints/handoff.ckpt"));
  std::ifstream s(out / "summary.json");
  const auto summary = nlohmann::json::parse(s);
  EXPECT_EQ(summary["handoff"]["criterion"], "max_fraction");
  EXPECT_EQ(summary["remaining_env_steps"], 8 * 24 * 5);
}

TEST(RunTraining, EvalSuccessHandoffNeedsThePeriodicEvaluation) {
  Config c = Tiny();
  c.budget.handoff.enabled = true;
  c.budget.handoff.eval_success_rate = 0.5;
  c.ppo.eval_every = 0;
  const fs::path out = Fresh("eval_handoff_without_eval");
  EXPECT_THROW(Train(c, out), UsageError);
  EXPECT_FALSE(fs::exists(out));
}

TEST(RunTraining, EvalPlateauHandoffNeedsThePeriodicEvaluation) {
  Config c = Tiny();
  c.budget.handoff.enabled = true;
  c.budget.handoff.plateau_env_steps = 1000;
  const fs::path out = Fresh("eval_plateau_without_eval");
  EXPECT_THROW(Train(c, out), UsageError);
  EXPECT_FALSE(fs::exists(out));
  // with the evaluation every iteration and a window of two iterations' steps, PPO hands off
  // two iterations after its last clear gain (with no success floor): the untrained policy never
  // succeeds, so the first evaluation (iteration 1) stays the best and iteration 3 ends the run,
  // before the cap (4)
  c.ppo.eval_every = 1;
  c.eval.episodes = 2;
  c.budget.handoff.success_rate = 0.0;
  c.budget.handoff.plateau_env_steps = 2 * 8 * 24;
  c.budget.handoff.plateau_min_success = 0.0;  // the floor is HandoffTracker's test
  const fs::path out2 = Fresh("eval_plateau");
  const TrainResult r = Train(c, out2);
  for (const auto& line : Metrics(out2)) ASSERT_EQ(line["eval_success"].get<double>(), 0.0);
  EXPECT_EQ(r.reason, StopReason::kEvalPlateau) << StopReasonName(r.reason);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_TRUE(fs::exists(out2 / "checkpoints/handoff.ckpt"));
}

TEST(RunTraining, PeriodicEvaluationFeedsTheHandoffAndTheCheckpoint) {
  Config c = Tiny();
  c.budget.handoff.enabled = true;
  c.budget.handoff.success_rate = 0.0;
  c.budget.handoff.max_fraction = 0.5;  // 3 iterations
  c.budget.handoff.eval_success_rate = 1.0;
  c.ppo.eval_every = 1;
  c.eval.episodes = 2;
  const fs::path out = Fresh("eval_handoff");
  const TrainResult r = Train(c, out);
  const auto lines = Metrics(out);
  ASSERT_EQ(lines.size(), 3u);
  ASSERT_TRUE(lines.back().contains("eval_success"));
  const double last_eval = lines.back()["eval_success"].get<double>();
  // an untrained reach policy does not succeed on every eval episode: the budget stops it
  ASSERT_LT(last_eval, 1.0);
  EXPECT_EQ(r.reason, StopReason::kMaxFraction);
  std::ifstream s(out / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(s)["eval_success"].get<double>(), last_eval);
  const Checkpoint ck = LoadCheckpoint(out / "checkpoints/handoff.ckpt", "reach");
  EXPECT_EQ(ck.state["handoff"]["eval_success"].get<double>(), last_eval);

  // the periodic evaluation validates on episodes of its own, not on the test episodes of
  // `tdes-eval policy --seed <eval.seed>`, which would then score the selection's own episodes
  const TaskEntry& task = FindTask("reach");
  const Policy policy = PolicyFromCheckpoint(ck);
  const EvalOptions validation = ValidationEvalOptions(c);
  const double last_return = lines.back()["eval_return"].get<double>();
  EXPECT_EQ(EvaluateMeanActions(task, LoadTaskModel(task), policy, validation).mean_return,
            last_return);
  EvalOptions test = validation;
  test.stream = Stream::kEvalEnv;
  EXPECT_NE(EvaluateMeanActions(task, LoadTaskModel(task), policy, test).mean_return, last_return);
}

TEST(HandoffTracker, SuccessWindowAndPlateau) {
  BudgetConfig b;
  b.total_env_steps = 1000;
  b.handoff.window = 4;
  b.handoff.success_rate = 0.75;
  b.handoff.plateau_iterations = 2;
  b.handoff.max_fraction = 0.5;
  HandoffTracker h(b);
  EXPECT_EQ(h.ppo_budget(), 500);
  EXPECT_EQ(h.Check(0, 100), StopReason::kNone);
  EXPECT_EQ(h.Check(450, 100), StopReason::kMaxFraction);
  const auto ep = [](bool s, double r) { return EpisodeStat{r, 10, s, s, false}; };
  std::vector<EpisodeStat> it1 = {ep(true, 1), ep(true, 1), ep(false, 1)};
  h.Observe(it1);
  EXPECT_EQ(h.Check(0, 100), StopReason::kNone);  // window not full
  std::vector<EpisodeStat> it2 = {ep(true, 2)};
  h.Observe(it2);  // window: 1 1 0 1 -> 0.75
  EXPECT_EQ(h.rolling_success(), 0.75);
  EXPECT_EQ(h.Check(0, 100), StopReason::kSuccessRate);

  b.handoff.success_rate = 0.0;
  HandoffTracker p(b);
  std::vector<EpisodeStat> four = {ep(false, 1), ep(false, 1), ep(false, 1), ep(false, 1)};
  p.Observe(four);  // best 1
  p.Observe({});    // no new best: stale 1
  EXPECT_EQ(p.Check(0, 100), StopReason::kNone);
  p.Observe({});  // stale 2
  EXPECT_EQ(p.Check(0, 100), StopReason::kPlateau);
  HandoffTracker q(b);
  q.FromJson(p.ToJson());
  EXPECT_EQ(q.Check(0, 100), StopReason::kPlateau);

  // mean-action success at the periodic evaluation: nothing before the first evaluation
  b.handoff.plateau_iterations = 0;
  b.handoff.eval_success_rate = 0.5;
  HandoffTracker e(b);
  EXPECT_TRUE(std::isnan(e.eval_success()));
  EXPECT_EQ(e.Check(0, 100), StopReason::kNone);
  e.ObserveEval(0.49, 0, 100);
  EXPECT_EQ(e.Check(0, 100), StopReason::kNone);
  e.ObserveEval(0.5, 0, 100);
  EXPECT_EQ(e.Check(0, 100), StopReason::kEvalSuccess);
  HandoffTracker e2(b);
  e2.FromJson(e.ToJson());
  EXPECT_EQ(e2.eval_success(), 0.5);
  EXPECT_EQ(e2.Check(0, 100), StopReason::kEvalSuccess);
  nlohmann::json old_state = e.ToJson();  // written before the criterion existed
  old_state.erase("eval_success");
  e2.FromJson(old_state);
  EXPECT_TRUE(std::isnan(e2.eval_success()));
  b.handoff.eval_success_rate = 0.0;  // off
  HandoffTracker e3(b);
  e3.ObserveEval(1.0, 0, 100);
  EXPECT_EQ(e3.Check(0, 100), StopReason::kNone);

  b.handoff.enabled = false;
  HandoffTracker off(b);
  EXPECT_EQ(off.ppo_budget(), 1000);
  EXPECT_EQ(off.Check(900, 100), StopReason::kNone);
  EXPECT_EQ(off.Check(901, 100), StopReason::kBudget);
}

// budget.handoff.plateau_env_steps: no evaluation beat the best by the margin for a window
TEST(HandoffTracker, EvalPlateauWaitsForAClearGain) {
  BudgetConfig b;
  b.total_env_steps = 100000;
  b.handoff.success_rate = 0.0;
  b.handoff.max_fraction = 1.0;
  b.handoff.plateau_env_steps = 1000;
  b.handoff.plateau_margin_se = 2.0;
  b.handoff.plateau_min_success = 0.4;
  HandoffTracker flat(b);  // a curve flat at zero has not started: no plateau however long
  flat.ObserveEval(0.0, 1000, 100);
  flat.ObserveEval(0.0, 2000, 100);
  EXPECT_EQ(flat.Check(90000, 10), StopReason::kNone);
  flat.ObserveEval(0.39, 3000, 100);
  EXPECT_EQ(flat.Check(90000, 10), StopReason::kNone);
  // 0.4 is within 2 SE of 0.39: the clock still runs from the last clear gain (at 3000), so the
  // plateau holds as soon as the floor is reached
  flat.ObserveEval(0.4, 4000, 100);
  EXPECT_EQ(flat.eval_best_env_steps(), 3000);
  EXPECT_EQ(flat.Check(4000, 10), StopReason::kEvalPlateau);
  HandoffTracker h(b);
  EXPECT_EQ(h.Check(5000, 10), StopReason::kNone);  // nothing before the first evaluation
  h.ObserveEval(0.5, 1000, 100);                    // best 0.5; 2 SE = 0.1
  EXPECT_EQ(h.Check(1999, 10), StopReason::kNone);
  EXPECT_EQ(h.Check(2000, 10), StopReason::kEvalPlateau);
  h.ObserveEval(0.55, 1500, 100);  // within the margin: the clock runs on, the bar rises
  EXPECT_EQ(h.eval_best(), 0.55);
  EXPECT_EQ(h.eval_best_env_steps(), 1000);
  EXPECT_EQ(h.Check(2000, 10), StopReason::kEvalPlateau);
  h.ObserveEval(0.66, 1800, 100);  // 0.66 > 0.55 + 2 sqrt(0.55 x 0.45 / 100) = 0.6495
  EXPECT_EQ(h.eval_best_env_steps(), 1800);
  EXPECT_EQ(h.Check(2000, 10), StopReason::kNone);
  EXPECT_EQ(h.Check(2799, 10), StopReason::kNone);
  EXPECT_EQ(h.Check(2800, 10), StopReason::kEvalPlateau);
  EXPECT_EQ(StopReasonName(StopReason::kEvalPlateau), "eval_plateau");
  EXPECT_TRUE(IsHandoff(StopReason::kEvalPlateau));
  HandoffTracker r(b);
  r.FromJson(h.ToJson());
  EXPECT_EQ(r.eval_best(), 0.66);
  EXPECT_EQ(r.Check(2800, 10), StopReason::kEvalPlateau);
  b.handoff.plateau_env_steps = 0;  // off
  HandoffTracker off(b);
  off.ObserveEval(0.5, 0, 100);
  EXPECT_EQ(off.Check(50000, 10), StopReason::kNone);
}

// ppo.select = best_validation: final.ckpt is the best periodic evaluation's policy
TEST(RunTraining, SelectBestValidationKeepsTheBestEvaluatedPolicy) {
  Config c = Tiny(8 * 24 * 8);
  c.ppo.eval_every = 1;
  c.eval.episodes = 4;
  c.ppo.select = "best_validation";
  const fs::path out = Fresh("select_best");
  Train(c, out);
  const auto lines = Metrics(out);
  ASSERT_EQ(lines.size(), 8u);
  // the best evaluation: highest success, ties to the higher return, then the earlier
  std::size_t best = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const double s = lines[i]["eval_success"].get<double>(),
                 bs = lines[best]["eval_success"].get<double>();
    if (s > bs || (s == bs && lines[i]["eval_return"].get<double>() >
                                  lines[best]["eval_return"].get<double>()))
      best = i;
  }
  ASSERT_NE(best, lines.size() - 1) << "the test needs a run whose last evaluation is not its best";
  const Checkpoint final_ck = LoadCheckpoint(out / "checkpoints/final.ckpt", "reach");
  EXPECT_EQ(final_ck.schedule.iteration, lines[best]["iteration"].get<std::int64_t>());
  EXPECT_EQ(Bytes(out / "checkpoints/final.ckpt"), Bytes(out / "checkpoints/best.ckpt"));
  std::ifstream s(out / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(s);
  EXPECT_EQ(summary["select"]["rule"], "best_validation");
  EXPECT_EQ(summary["select"]["iteration"].get<std::int64_t>(),
            lines[best]["iteration"].get<std::int64_t>());
  EXPECT_EQ(summary["ppo_env_steps"].get<std::int64_t>(),
            8 * 24 * 8);  // the whole budget was spent
  // the rule needs the evaluations it selects among
  c.ppo.eval_every = 0;
  EXPECT_THROW(ParseConfig(ConfigToYaml(c), "test", {}, CheckTaskConfig), UsageError);
}

nlohmann::json Summary(const fs::path& run) {
  std::ifstream s(run / "summary.json");
  return nlohmann::json::parse(s);
}

// A selecting run interrupted before its first evaluation and resumed selects what it would have
// uninterrupted: the policy it resumes from is no candidate (here no evaluation falls within the
// budget, so neither run selects and final.ckpt is the last iterate).
TEST(RunTraining, AnInterruptedSelectingRunKeepsItsOwnCandidates) {
  Config c = Tiny();
  c.ppo.eval_every = 100;
  c.eval.episodes = 4;
  c.ppo.select = "best_validation";
  const fs::path a = Fresh("select_straight"), b = Fresh("select_interrupted");
  Train(c, a);
  ASSERT_TRUE(Train(c, b, false, 3).interrupted);
  Train(c, b, /*resume=*/true);
  EXPECT_EQ(Bytes(a / "checkpoints/final.ckpt"), Bytes(b / "checkpoints/final.ckpt"));
  EXPECT_FALSE(fs::exists(b / "checkpoints/best.ckpt"));
  EXPECT_EQ(Summary(b)["select"], Summary(a)["select"]);
  EXPECT_TRUE(Summary(b)["select"]["validation_success"].is_null());
}

// The PPO-only arm: a run stopped at its handoff and resumed with the handoff off offers the
// handoff policy for selection, as ES offers its generation-0 center.
TEST(RunTraining, AContinuedHandoffOffersItsStartingPolicy) {
  Config c = Tiny(8 * 24 * 10);
  c.ppo.eval_every = 100;
  c.eval.episodes = 4;
  c.ppo.select = "best_validation";
  c.budget.handoff.enabled = true;
  c.budget.handoff.success_rate = 0.0;
  c.budget.handoff.max_fraction = 0.5;  // 5 iterations
  const fs::path out = Fresh("select_continued");
  ASSERT_EQ(Train(c, out).reason, StopReason::kMaxFraction);
  c.budget.handoff.enabled = false;
  EXPECT_EQ(Train(c, out, /*resume=*/true).iterations, 10);
  EXPECT_EQ(Summary(out)["select"]["iteration"], 5);
  EXPECT_FALSE(Summary(out)["select"]["validation_success"].is_null());
  EXPECT_EQ(LoadCheckpoint(out / "checkpoints/final.ckpt", "reach").schedule.iteration, 5);
}

}  // namespace
}  // namespace tdes
