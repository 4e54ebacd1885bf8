// PPO speed: update throughput for the Lift-Cube networks against the same update in PyTorch,
// and the split of a rollout into physics, policy inference and the rest.
//
//   ppo_benchmark [--threads=N] [--envs=N] [--steps=N] [--task=NAME] [--no-torch] [google benchmark flags]
//
// BM_PpoUpdate: one PPO update as PpoTrainer runs it (threads over fixed minibatch chunks) (epochs x minibatches of gather, loss + exact gradient, grad-norm
// clip, Adam) on a random batch of num_envs x steps_per_env samples; "samples/s" counts every
// sample of every epoch. Afterwards the program runs benchmarks/ppo_reference_torch.py with the
// same shapes and thread count (Debian's python3-torch, CPU), in float32 and float64.
// BM_Rollout: PpoTrainer iterations on a real task, reporting the fraction of collection time
// spent in VecEnv::Step (physics), in actor/critic forward passes (inference) and elsewhere.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "tdes/core/config.h"
#include "tdes/nn/actor_critic.h"
#include "tdes/nn/adam.h"
#include "tdes/nn/gaussian.h"
#include "tdes/rl/ppo.h"
#include "tdes/rl/ppo_loss.h"

namespace {

int g_threads = 2;
int g_envs = 512;
int g_steps = 24;
std::string g_task = "lift_cube";
constexpr int kObs = 36, kAct = 8, kEpochs = 5, kMinibatches = 4;

void BM_PpoUpdate(benchmark::State& state) {
  using namespace tdes;
  Eigen::setNbThreads(1);  // as PpoTrainer: threads split the minibatch, not the GEMMs
  const int batch = g_envs * g_steps;
  const int mb = batch / kMinibatches;
  ActorCritic net(kObs, kAct, {256, 128, 64}, Activation::kElu, {256, 128, 64}, Activation::kElu,
                  1.0, false, 10.0);
  net.Init(1);
  Rng rng(2);
  RowMatrix obs(batch, kObs), actions(batch, kAct);
  for (Eigen::Index i = 0; i < obs.size(); ++i) obs.data()[i] = rng.Normal();
  MlpBuffers ws;
  RowMatrix mean = net.policy().actor().Forward(obs, ws);
  actions = mean;
  for (Eigen::Index i = 0; i < actions.size(); ++i) actions.data()[i] += rng.Normal();
  Vector logp, adv(batch), ret(batch), values = net.critic().Forward(obs, ws).col(0);
  GaussianLogProb(mean, net.policy().log_std(), actions, logp);
  for (int i = 0; i < batch; ++i) {
    adv[i] = rng.Normal();
    ret[i] = values[i] + rng.Normal();
  }
  Adam adam(net.num_trainable());
  PpoLossOptions opt;
  opt.entropy_coef = 0.006;
  opt.threads = g_threads;
  PpoLossBuffers lws;
  PpoBatch b;
  b.old_log_std = net.policy().log_std();
  b.obs.resize(mb, kObs);
  b.actions.resize(mb, kAct);
  b.old_mean.resize(mb, kAct);
  b.old_log_prob.resize(mb);
  b.advantages.resize(mb);
  b.returns.resize(mb);
  b.old_values.resize(mb);
  Vector grad, flat;
  std::vector<Eigen::Index> perm(batch);
  for (auto _ : state) {
    for (int e = 0; e < kEpochs; ++e) {
      for (int i = 0; i < batch; ++i) perm[i] = i;
      for (int i = batch - 1; i > 0; --i) std::swap(perm[i], perm[rng.Below(i + 1)]);
      for (int m = 0; m < kMinibatches; ++m) {
        for (int r = 0; r < mb; ++r) {
          const Eigen::Index k = perm[m * mb + r];
          b.obs.row(r) = obs.row(k);
          b.actions.row(r) = actions.row(k);
          b.old_mean.row(r) = mean.row(k);
          b.old_log_prob[r] = logp[k];
          b.advantages[r] = adv[k];
          b.returns[r] = ret[k];
          b.old_values[r] = values[k];
        }
        PpoLossAndGradient(net, b, opt, grad, lws);
        ClipGradNorm(grad, 1.0);
        net.GatherTrainable(flat);
        adam.Step(flat, grad, 1e-4);
        net.ScatterTrainable(flat);
      }
    }
  }
  state.counters["samples/s"] = benchmark::Counter(static_cast<double>(batch) * kEpochs * state.iterations(),
                                                   benchmark::Counter::kIsRate);
  state.counters["batch"] = batch;
  state.counters["threads"] = g_threads;
}

void BM_Rollout(benchmark::State& state) {
  using namespace tdes;
  Config c = ParseConfig("task: " + g_task + "\n", "benchmark");
  c.env.num_envs = static_cast<int>(state.range(0));
  c.ppo.steps_per_env = g_steps;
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

BENCHMARK(BM_PpoUpdate)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();
BENCHMARK(BM_Rollout)->Arg(64)->Arg(256)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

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
    } else if (std::strncmp(argv[i], "--task=", 7) == 0) {
      g_task = argv[i] + 7;
    } else if (std::strcmp(argv[i], "--no-torch") == 0) {
      torch = false;
    } else {
      rest.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (torch) {
    // the reference lives beside this file; TDES_ASSET_DIR is <source>/assets
    const std::string script = std::string(TDES_ASSET_DIR) + "/../benchmarks/ppo_reference_torch.py";
    for (const char* dtype : {"float32", "float64"}) {
      const std::string cmd = "/usr/bin/python3 " + script + " --threads " + std::to_string(g_threads) +
                              " --envs " + std::to_string(g_envs) + " --steps " + std::to_string(g_steps) +
                              " --dtype " + dtype;
      std::fflush(stdout);
      if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "torch reference failed: %s\n", cmd.c_str());
    }
  }
  return 0;
}
