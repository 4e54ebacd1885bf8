// Env stepping throughput per registered task, against the raw mj_step rate of the same scene.
//
// EnvStep/<task>/<envs>/<threads>: VecEnv::Step with zero actions (the arm holds its pose, episodes
//   time out and auto-reset), items = env (policy) steps.
// Physics/<task>/<envs>/<threads>: the same mjData states, copied after one env step so ctrl and
//   qfrc_applied hold the controller's last command, advanced by `decimation` plain mj_step calls
//   per item with no task code: the physical limit of that scene. items = env-step equivalents.
// The task's own cost is EnvStep time / Physics time - 1 (scripts/bench_report.py prints it).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <vector>

#include "tdes/env/registry.h"
#include "tdes/env/vec_env.h"

namespace tdes {
namespace {

void EnvStep(benchmark::State& state, const std::string& task) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  VecEnv envs(task, n, /*seed=*/0, Stream::kEnv, threads);
  envs.Reset();
  RowMatrix actions = RowMatrix::Zero(n, envs.action_dim());
  for (auto _ : state) {
    envs.Step(actions);
    benchmark::DoNotOptimize(envs.rewards().data());
  }
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["unstable"] = static_cast<double>(envs.unstable_resets());
}

void Physics(benchmark::State& state, const std::string& task) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  VecEnv envs(task, n, /*seed=*/0, Stream::kEnv, threads);
  envs.Reset();
  envs.Step(RowMatrix::Zero(n, envs.action_dim()));
  const mjModel* m = envs.model().get();
  std::vector<MjDataPtr> datas;
  for (int i = 0; i < n; ++i) {
    datas.push_back(MakeData(m));
    mj_copyData(datas.back().get(), m, envs.env(i).data());
  }
  const int decimation = envs.spec().decimation;
  for (auto _ : state) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < decimation; ++k) mj_step(m, datas[i].get());
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
}

}  // namespace
}  // namespace tdes

int main(int argc, char** argv) {
  for (const std::string& task : tdes::TaskNames()) {
    for (const char* kind : {"EnvStep", "Physics"}) {
      auto fn = std::string(kind) == "EnvStep" ? tdes::EnvStep : tdes::Physics;
      benchmark::RegisterBenchmark((std::string(kind) + "/" + task).c_str(),
                                   [fn, task](benchmark::State& s) { fn(s, task); })
          ->ArgsProduct({{64, 512}, {1, 2}})
          ->ArgNames({"envs", "threads"})
          ->UseRealTime()
          ->MinTime(1.0)
          ->Unit(benchmark::kMillisecond);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
