// PPO speed: update throughput for a task config's networks against the same update in PyTorch,
// and the split of a rollout into physics, policy inference and the rest.
//
//   ppo_benchmark [--threads=N] [--envs=N] [--steps=N] [--config=FILE] [--set=K=V]... [--no-torch]
//                 [google benchmark flags]
//
// BM_PpoUpdate: PpoTrainer's own update (epochs x minibatches of gather, loss + exact gradient,
// grad-norm clip, Adam) on the batch of a real rollout of num_envs x steps_per_env samples, with
// the networks, epochs and minibatches of --config (default configs/lift_cube.yaml) and its --set
// overrides (e.g. the paper's networks: --set=ppo.actor.hidden=[256,128,64]); only the update is
// timed. "samples/s" counts every sample of every epoch. Afterwards the program runs
// benchmarks/ppo_reference_torch.py with the same shapes and thread count (Debian's python3-torch,
// CPU), in float32 and float64.
// BM_Rollout: PpoTrainer iterations on the config's task, reporting the fraction of collection time
// spent in VecEnv::Step (physics), in actor/critic forward passes (inference) and elsewhere.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "tdes/core/config.h"
#include "tdes/env/registry.h"
#include "tdes/env/task_config.h"
#include "tdes/rl/ppo.h"

namespace {

int g_threads = 2;
int g_envs = 512;
int g_steps = 24;
// the reference lives beside this file; TDES_ASSET_DIR is <source>/assets
const std::string kSourceDir = std::string(TDES_ASSET_DIR) + "/..";
std::string g_config = kSourceDir + "/configs/lift_cube.yaml";
std::vector<std::string> g_sets;

tdes::Config BenchConfig(int envs) {
  tdes::Config c = tdes::LoadConfig(g_config, g_sets, tdes::CheckTaskConfig);
  c.env.num_envs = envs;
  c.ppo.steps_per_env = g_steps;
  c.ppo.eval_every = 0;
  return c;
}

void BM_PpoUpdate(benchmark::State& state) {
  const tdes::Config c = BenchConfig(g_envs);
  tdes::PpoTrainer t(c, g_threads, 0);
  for (auto _ : state) state.SetIterationTime(t.Iterate().update_seconds);
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(t.batch_size()) * c.ppo.epochs * state.iterations(),
                         benchmark::Counter::kIsRate);
  state.counters["batch"] = static_cast<double>(t.batch_size());
  state.counters["threads"] = g_threads;
}

void BM_Rollout(benchmark::State& state) {
  using namespace tdes;
  Config c = BenchConfig(static_cast<int>(state.range(0)));
  c.ppo.epochs = 1;
  c.ppo.minibatches = 1;
  PpoTrainer t(c, g_threads, 0);
  double physics = 0, inference = 0, collect = 0, steps = 0;
  for (auto _ : state) {
    const PpoIterationStats s = t.Iterate();
    physics += s.physics_seconds;
    inference += s.inference_seconds;
    collect += s.collect_seconds;
    steps += static_cast<double>(c.env.num_envs) * g_steps;
  }
  state.counters["physics_frac"] = physics / collect;
  state.counters["inference_frac"] = inference / collect;
  state.counters["rest_frac"] = (collect - physics - inference) / collect;
  state.counters["collect_steps/s"] = steps / collect;
  state.counters["threads"] = g_threads;
}

}  // namespace

BENCHMARK(BM_PpoUpdate)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseManualTime();
BENCHMARK(BM_Rollout)
    ->Arg(64)
    ->Arg(256)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

int main(int argc, char** argv) {
  bool torch = true;
  std::vector<char*> rest = {argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--threads=", 10) == 0) {
      g_threads = std::atoi(argv[i] + 10);
    } else if (std::strncmp(argv[i], "--envs=", 7) == 0) {
      g_envs = std::atoi(argv[i] + 7);
    } else if (std::strncmp(argv[i], "--steps=", 8) == 0) {
      g_steps = std::atoi(argv[i] + 8);
    } else if (std::strncmp(argv[i], "--config=", 9) == 0) {
      g_config = argv[i] + 9;
    } else if (std::strncmp(argv[i], "--set=", 6) == 0) {
      g_sets.emplace_back(argv[i] + 6);
    } else if (std::strcmp(argv[i], "--no-torch") == 0) {
      torch = false;
    } else {
      rest.push_back(argv[i]);
    }
  }
  try {
    BenchConfig(g_envs);  // a bad --config or --set: one line and exit 2, before any timing
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ppo_benchmark: %s\n", e.what());
    return 2;
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (torch) {
    const tdes::Config c = BenchConfig(g_envs);
    const tdes::TaskSpec& spec = tdes::FindTask(c.task).spec;
    std::ostringstream shapes;
    shapes << " --obs " << spec.obs_dim << " --act " << spec.action_dim << " --epochs "
           << c.ppo.epochs << " --minibatches " << c.ppo.minibatches << " --entropy "
           << c.ppo.entropy_coef << " --actor-activation " << c.ppo.actor.activation
           << " --critic-activation " << c.ppo.critic.activation << " --actor";
    for (int h : c.ppo.actor.hidden) shapes << ' ' << h;
    shapes << " --critic";
    for (int h : c.ppo.critic.hidden) shapes << ' ' << h;
    const std::string script = kSourceDir + "/benchmarks/ppo_reference_torch.py";
    for (const char* dtype : {"float32", "float64"}) {
      const std::string cmd = "/usr/bin/python3 " + script + " --threads " +
                              std::to_string(g_threads) + " --envs " + std::to_string(g_envs) +
                              " --steps " + std::to_string(g_steps) + shapes.str() + " --dtype " +
                              dtype;
      std::fflush(stdout);
      if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "torch reference failed: %s\n", cmd.c_str());
    }
  }
  return 0;
}
