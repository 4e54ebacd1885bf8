// ES refiner costs per generation on Lift-Cube's actor (36 -> 256 -> 128 -> 64 -> 8, 51,144
// parameters): noise throughput per law, the ES overhead (candidate construction, ranks,
// gradient, update) and the rollout time of the same population, for 16 to 128 pairs and 1 or 2
// threads. Run: es_benchmark --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <omp.h>

#include <vector>

#include "tdes/core/rng.h"
#include "tdes/env/registry.h"
#include "tdes/es/estimator.h"
#include "tdes/es/noise.h"
#include "tdes/es/optimizer.h"
#include "tdes/es/policy_fitness.h"
#include "tdes/es/refiner.h"
#include "tdes/nn/policy.h"

namespace tdes {
namespace {

Policy LiftCubeActor() {
  const TaskSpec& spec = FindTask("lift_cube").spec;
  Policy p(spec.obs_dim, spec.action_dim, {256, 128, 64}, Activation::kElu, 1.0, false, 10.0);
  Rng rng(1);
  p.actor().Init(rng);
  return p;
}

void BM_NoiseFill(benchmark::State& state) {
  const auto names = PerturbationLaw::Names();
  const NoiseGenerator noise(1, PerturbationLaw::FromName(names[state.range(0)]));
  std::vector<double> u(51144);
  std::uint64_t pair = 0;
  for (auto _ : state) {
    noise.Fill(0, pair++, 0, u);
    benchmark::DoNotOptimize(u.data());
  }
  state.SetLabel(names[state.range(0)]);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(u.size()));
}
BENCHMARK(BM_NoiseFill)->DenseRange(0, 6);

// everything a generation does besides the rollouts, for m pairs on t threads
void BM_EsOverhead(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const Policy policy = LiftCubeActor();
  std::vector<double> theta(policy.parameters().data(),
                            policy.parameters().data() + policy.num_parameters());
  const NoiseGenerator noise(1, PerturbationLaw(LawKind::kTriangular));
  EsOptimizer opt({}, theta.size());
  std::vector<double> fit(2 * m), scores(2 * m), w(m), g(theta.size()), up(theta.size());
  std::vector<std::vector<double>> cand(threads, std::vector<double>(theta.size()));
  Rng rng(2);
  std::uint64_t gen = 0;
  for (auto _ : state) {
    // candidate construction, as the fitness workers do it
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int c = 0; c < 2 * m; ++c) {
      const int t = omp_get_thread_num();
      noise.Candidate(gen, c / 2, c % 2 ? -1.0 : 1.0, 0.0125, theta, cand[t]);
      benchmark::DoNotOptimize(cand[t].data());
    }
    for (double& f : fit) f = rng.Normal();
    CenteredRanks(fit, scores);
    PairWeights(scores, w);
    EstimateGradient(noise, gen, w, 0.0125, g, threads);
    opt.Step(theta, g, up);
    ++gen;
  }
  state.counters["pairs"] = m;
  state.counters["threads"] = threads;
}
BENCHMARK(BM_EsOverhead)
    ->ArgsProduct({{16, 32, 64, 128}, {1, 2}})
    ->Unit(benchmark::kMillisecond);

// the rollouts of one generation (2m candidates x 1 episode of 250 steps)
void BM_Rollout(benchmark::State& state) {
  const int m = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const TaskEntry& task = FindTask("lift_cube");
  const SharedModel model = LoadTaskModel(task);
  const Policy policy = LiftCubeActor();
  std::vector<double> theta(policy.parameters().data(),
                            policy.parameters().data() + policy.num_parameters());
  PolicyFitness fitness(task, model, policy, {.seed = 1, .threads = threads});
  const NoiseGenerator noise(1, PerturbationLaw(LawKind::kTriangular));
  std::vector<double> fit(2 * m);
  std::int64_t steps = 0;
  std::uint64_t gen = 0;
  for (auto _ : state) {
    const Population pop{&noise, gen++, theta, 0.0125, m};
    steps += fitness.Evaluate(pop, 0, 2 * m, fit);
  }
  state.counters["pairs"] = m;
  state.counters["threads"] = threads;
  state.counters["steps_per_second"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Rollout)
    ->ArgsProduct({{16, 128}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace tdes

BENCHMARK_MAIN();
