// rliable-grade statistics over a results table: the mathematics of tdes-eval stats (its JSON and
// Markdown rendering: eval/stats_report.h; the command: eval/stats_command.h).
//
// Definitions follow rliable (Agarwal et al. 2021, google-research/rliable) and the SciPy/NumPy
// functions it calls, so the point estimates are the numbers rliable would print:
// - percentiles: NumPy's default linear interpolation, h = (n - 1) q;
// - IQM: scipy.stats.trim_mean(x, 0.25) over all runs of all tasks pooled: int(0.25 n) values
//   are cut from each end (so n = 5 cuts one, n = 3 cuts none);
// - mean and median: of the per-task means;
// - optimality gap: gamma - mean(min(x, gamma)) over all runs pooled, gamma = 1;
// - probability of improvement P(X > Y): per task U / (n_x n_y), U the Mann-Whitney statistic of
//   X (pairs with x > y count 1, ties 1/2), averaged over tasks;
// - performance profile: the fraction of all runs with score > tau.
//
// Confidence intervals are percentile intervals of a stratified bootstrap: each rep resamples,
// independently within every task, n_t runs with replacement from that task's n_t runs, for
// every method independently. One resample of every method per rep drives all statistics of that
// rep (so P(X > Y) resamples X and Y independently, as rliable's StratifiedIndependentBootstrap
// does); each statistic's bootstrap distribution is the same as with a separate bootstrap per
// statistic, only the joint draws are shared. The profile uses its own reps (2000 by default, as
// rliable's create_performance_profile) from separate streams.
//
// Draws come from tdes::Rng streams keyed by (seed, kBootstrap, hash of task and method name), so
// a method's intervals do not change when rows are reordered or other methods are added.
//
// Resamples are kept as counts over each task's sorted runs, which turns every statistic into one
// linear pass (IQM: a walk over the pooled sorted runs; U: prefix sums of the other method's
// counts), with no sorting inside the bootstrap loop.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tdes/eval/results_csv.h"

namespace tdes {

// --- point statistics on plain samples ---------------------------------------------------------

double Mean(std::span<const double> x);
// sample standard deviation (ddof 1); NaN for fewer than two values
double SampleStd(std::span<const double> x);
// NumPy's default (linear) percentile, q in [0, 100]; x need not be sorted
double Percentile(std::span<const double> x, double q);
double Median(std::span<const double> x);
// scipy.stats.trim_mean(x, proportion): cuts int(proportion * n) values from each end
double TrimMean(std::span<const double> x, double proportion);
// Mann-Whitney U of x over y divided by n_x n_y, ties counted 1/2
double ProbabilityOfImprovement(std::span<const double> x, std::span<const double> y);

// --- aggregates over tasks: runs[t] holds one method's scores on task t ------------------------

using TaskRuns = std::vector<std::vector<double>>;

double AggregateIqm(const TaskRuns& runs);
double AggregateMean(const TaskRuns& runs);
double AggregateMedian(const TaskRuns& runs);
double AggregateOptimalityGap(const TaskRuns& runs, double gamma = 1.0);
double AggregateProbabilityOfImprovement(const TaskRuns& x, const TaskRuns& y);
// fraction of all runs with score > tau, for each tau
std::vector<double> ScoreDistribution(const TaskRuns& runs, std::span<const double> taus);

// --- the stats report -------------------------------------------------------------------------

struct StatsOptions {
  int reps = 50000;          // bootstrap reps for the aggregates and P(improvement)
  int profile_reps = 2000;   // bootstrap reps for the performance profile
  int profile_points = 101;  // tau grid on [0, 1]
  std::uint64_t seed = 0;
  double confidence = 0.95;
  std::string baseline;  // empty: every ordered pair of methods
};

struct Interval {
  double low = 0.0;
  double high = 0.0;
};

struct TaskMethodSummary {
  int n = 0;
  double mean = 0.0, std = 0.0, min = 0.0, max = 0.0, p5 = 0.0, p95 = 0.0;
};

struct MethodAggregate {
  double iqm = 0.0, mean = 0.0, median = 0.0, optimality_gap = 0.0;
  Interval iqm_ci, mean_ci, median_ci, optimality_gap_ci;
};

struct Improvement {
  std::string x, y;
  double p = 0.0;
  Interval ci;
};

struct Profile {
  std::vector<double> fraction, ci_low, ci_high;
};

struct StatsReport {
  std::string source;
  std::vector<std::string> tasks, methods;
  std::vector<std::vector<TaskMethodSummary>> per_task;  // [task][method]
  std::vector<MethodAggregate> aggregate;                // [method]
  std::vector<Improvement> improvements;
  std::vector<double> tau;
  std::vector<Profile> profiles;  // [method]
  StatsOptions options;
};

TaskMethodSummary Summarize(std::span<const double> x);

// Bootstrap intervals of the four aggregates for one method (reps resamples from streams keyed by
// seed and the task and method names). Exposed for tests and the benchmark.
MethodAggregate BootstrapAggregate(const TaskRuns& runs, const std::vector<std::string>& tasks,
                                   const std::string& method, const StatsOptions& options);

// Validates options against the table (UsageError) and computes everything.
StatsReport ComputeStats(const ResultsTable& table, const StatsOptions& options);

}  // namespace tdes
