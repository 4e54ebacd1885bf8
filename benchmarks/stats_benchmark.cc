// Times tdes-eval stats' bootstrap on the paper's shape: 3 tasks x 4 methods x 9 seeds, 50000
// reps (goal: under 2 s on one core). benchmarks/stats_reference.py builds the same table with the
// same integer formula and times the NumPy reference of the same bootstrap.
#include <benchmark/benchmark.h>

#include <string>

#include "tdes/eval/results_csv.h"
#include "tdes/eval/stats.h"

namespace {

tdes::ResultsTable Synthetic(int tasks, int methods, int seeds) {
  std::string csv = "task,method,seed,success_rate\n";
  for (int t = 0; t < tasks; ++t) {
    for (int m = 0; m < methods; ++m) {
      for (int s = 0; s < seeds; ++s) {
        const int k = 30 + (t * 53 + m * 31 + s * 17 + s * s * 7) % 41 + 8 * m;
        csv += "task" + std::to_string(t) + ",method" + std::to_string(m) + "," +
               std::to_string(s) + "," + std::to_string(k / 100.0) + "\n";
      }
    }
  }
  return tdes::ParseResultsCsv(csv, "synthetic");
}

// the whole report: aggregates, P(improvement) and profiles
void BM_ComputeStats(benchmark::State& state) {
  const tdes::ResultsTable table = Synthetic(3, 4, 9);
  tdes::StatsOptions options;
  options.reps = static_cast<int>(state.range(0));
  if (state.range(1) != 0) options.baseline = "method0";
  for (auto _ : state) {
    tdes::StatsReport report = tdes::ComputeStats(table, options);
    benchmark::DoNotOptimize(report);
  }
  state.counters["reps"] = static_cast<double>(options.reps);
  state.SetLabel(state.range(1) != 0 ? "3x4x9, baseline pairs" : "3x4x9, all 12 ordered pairs");
}
BENCHMARK(BM_ComputeStats)
    ->Args({50000, 1})
    ->Args({50000, 0})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

// one method's four aggregate intervals
void BM_BootstrapAggregate(benchmark::State& state) {
  const tdes::ResultsTable table = Synthetic(3, 1, 9);
  tdes::TaskRuns runs;
  for (const auto& task : table.scores) runs.push_back(task[0]);
  tdes::StatsOptions options;
  options.reps = static_cast<int>(state.range(0));
  for (auto _ : state) {
    tdes::MethodAggregate a = tdes::BootstrapAggregate(runs, table.tasks, "method0", options);
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_BootstrapAggregate)->Arg(50000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
