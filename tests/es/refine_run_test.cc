#include "tdes/es/refine_run.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tdes/core/checkpoint.h"
#include "tdes/core/error.h"
#include "tdes/exp/train.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("tdes_refine_run_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  return p;
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// a tiny reach PPO run (6 iterations) and room for a few ES generations of 2 pairs
Config Tiny() {
  Config c = ParseConfig("task: reach\n", "test");
  c.threads = 2;
  c.seed = 3;
  c.env.num_envs = 8;
  c.budget.total_env_steps = 8 * 24 * 6 + 4 * 2 * 2 * 250;
  c.budget.handoff.enabled = true;
  c.budget.handoff.success_rate = 0.0;  // off: PPO stops at max_fraction
  c.budget.handoff.max_fraction = 8.0 * 24 * 6 / static_cast<double>(c.budget.total_env_steps);
  c.ppo.epochs = 1;
  c.ppo.minibatches = 2;
  c.ppo.actor.hidden = {16};
  c.ppo.critic.hidden = {16};
  c.es.pairs = 2;
  c.es.eval_every = 0;
  c.es.checkpoint_every = 1;
  return c;
}

TEST(RunRefinement, ResumeRefusesACheckpointOfAnotherInstructionSet) {
  const fs::path pre = Fresh("pre"), es = Fresh("es");
  TrainOptions t;
  t.config = Tiny();
  t.out = pre;
  t.log_every_seconds = 1e9;
  const TrainResult trained = RunTraining(t);
  ASSERT_FALSE(trained.interrupted);
  RefineOptions r;
  r.config = Tiny();
  r.from = trained.checkpoint;
  r.out = es;
  r.log_every_seconds = 1e9;
  r.stop_requested = [] { return true; };  // stop after the first generation
  ASSERT_TRUE(RunRefinement(r).interrupted);
  const fs::path latest = es / "checkpoints/latest.ckpt";
  Checkpoint c = LoadCheckpoint(latest);
  c.build_isa = "x86_64 sse4.2";  // as if written by a build for an older CPU
  SaveCheckpoint(c, latest);
  const std::string before = Bytes(es / "metrics.jsonl");
  r.resume = true;
  r.stop_requested = nullptr;
  try {
    RunRefinement(r);
    FAIL() << "resumed across instruction sets";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("'x86_64 sse4.2'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Bytes(es / "metrics.jsonl"), before);  // nothing written
}

}  // namespace
}  // namespace tdes
