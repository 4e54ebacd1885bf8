#include "tdes/eval/stats.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "tdes/core/error.h"
#include "tdes/eval/results_csv.h"
#include "tdes/eval/stats_report.h"

namespace tdes {
namespace {

constexpr double kTol = 1e-12;

// --- hand-worked cases -------------------------------------------------------------------------

TEST(Stats, PercentileIsNumpyLinear) {
  const std::vector<double> x = {4, 1, 3, 2};
  // h = 3 q: p5 -> 0.15 between 1 and 2, p95 -> 2.85 between 3 and 4
  EXPECT_NEAR(Percentile(x, 5), 1.15, kTol);
  EXPECT_NEAR(Percentile(x, 95), 3.85, kTol);
  EXPECT_NEAR(Percentile(x, 50), 2.5, kTol);
  EXPECT_EQ(Percentile(x, 0), 1.0);
  EXPECT_EQ(Percentile(x, 100), 4.0);
  EXPECT_EQ(Percentile(std::vector<double>{0.3}, 5), 0.3);
  EXPECT_EQ(Median(std::vector<double>{0.3, 0.1, 0.2}), 0.2);
}

TEST(Stats, MeanAndSampleStd) {
  const std::vector<double> x = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_NEAR(Mean(x), 5.0, kTol);
  // squared deviations sum to 32, ddof 1
  EXPECT_NEAR(SampleStd(x), std::sqrt(32.0 / 7.0), kTol);
  EXPECT_TRUE(std::isnan(SampleStd(std::vector<double>{0.5})));
  EXPECT_EQ(SampleStd(std::vector<double>{0.5, 0.5}), 0.0);
}

// the definition: every pair of runs, a tie counting half
double PairwiseProbabilityOfImprovement(const std::vector<double>& x,
                                        const std::vector<double>& y) {
  double u = 0.0;
  for (const double a : x) {
    for (const double b : y) u += a > b ? 1.0 : (a == b ? 0.5 : 0.0);
  }
  return u / (static_cast<double>(x.size()) * static_cast<double>(y.size()));
}

TEST(Stats, ProbabilityOfImprovementEqualsThePairwiseDefinitionBitForBit) {
  std::mt19937_64 gen(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int nx = 1 + static_cast<int>(gen() % 40), ny = 1 + static_cast<int>(gen() % 40);
    // few distinct values on even trials (many ties), continuous ones on odd trials
    const auto draw = [&] {
      return trial % 2 == 0 ? static_cast<double>(gen() % 5) / 4.0
                            : std::uniform_real_distribution<double>(0.0, 1.0)(gen);
    };
    std::vector<double> x(nx), y(ny);
    for (double& v : x) v = draw();
    for (double& v : y) v = draw();
    EXPECT_EQ(ProbabilityOfImprovement(x, y), PairwiseProbabilityOfImprovement(x, y)) << trial;
  }
}

TEST(Stats, ProbabilityOfImprovementIsNotQuadratic) {
  // 300000 runs a side: 9e10 pairs, a minute or more pairwise
  std::vector<double> x(300000), y(300000);
  for (std::size_t i = 0; i < x.size(); ++i) {
    x[i] = static_cast<double>((i * 7919) % 1000) / 1000.0;
    y[i] = static_cast<double>((i * 104729) % 997) / 997.0;
  }
  const auto start = std::chrono::steady_clock::now();
  const double p = ProbabilityOfImprovement(x, y);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GT(p, 0.4);
  EXPECT_LT(p, 0.6);
  EXPECT_LT(seconds, 3.0);
}

TEST(Stats, TrimMeanCutsIntOfAQuarterFromEachEnd) {
  EXPECT_NEAR(TrimMean(std::vector<double>{1, 2, 3, 100}, 0.25), 2.5, kTol);          // n 4: cut 1
  EXPECT_NEAR(TrimMean(std::vector<double>{100, 1, 2, 3, 4}, 0.25), 3.0, kTol);       // n 5: cut 1
  EXPECT_NEAR(TrimMean(std::vector<double>{0, 1, 10}, 0.25), 11.0 / 3.0, kTol);       // n 3: none
  EXPECT_NEAR(TrimMean(std::vector<double>{0, 1, 2, 3, 4, 5, 60}, 0.25), 3.0, kTol);  // 7: 1
  EXPECT_NEAR(TrimMean(std::vector<double>{-9, -9, 1, 2, 3, 4, 9, 9}, 0.25), 2.5, kTol);  // 8: 2
  EXPECT_EQ(TrimMean(std::vector<double>{0.7}, 0.25), 0.7);
}

TEST(Stats, ProbabilityOfImprovementCountsTiesHalf) {
  // 1 vs 1 twice: two ties; 0 vs 1 twice: losses -> (0.5 + 0.5) / 4
  EXPECT_NEAR(ProbabilityOfImprovement(std::vector<double>{1, 0}, std::vector<double>{1, 1}), 0.25,
              kTol);
  EXPECT_EQ(ProbabilityOfImprovement(std::vector<double>{0.5}, std::vector<double>{0.5}), 0.5);
  EXPECT_EQ(ProbabilityOfImprovement(std::vector<double>{1, 2, 3}, std::vector<double>{0}), 1.0);
  EXPECT_EQ(ProbabilityOfImprovement(std::vector<double>{0}, std::vector<double>{1, 2}), 0.0);
  const std::vector<double> same = {0.2, 0.9, 0.4, 0.4};
  EXPECT_EQ(ProbabilityOfImprovement(same, same), 0.5);
  // P(X > Y) + P(Y > X) = 1
  const std::vector<double> a = {0.1, 0.5, 0.5, 0.9}, b = {0.5, 0.2, 0.7};
  EXPECT_NEAR(ProbabilityOfImprovement(a, b) + ProbabilityOfImprovement(b, a), 1.0, kTol);
}

TEST(Stats, AggregatesOverTasks) {
  const TaskRuns runs = {{0.2}, {0.4}, {0.6}, {1.0}};
  EXPECT_NEAR(AggregateMean(runs), 0.55, kTol);
  EXPECT_NEAR(AggregateMedian(runs), 0.5, kTol);  // even number of task means
  EXPECT_NEAR(AggregateIqm(runs), 0.5, kTol);     // pooled n 4: cut 0.2 and 1.0
  EXPECT_NEAR(AggregateOptimalityGap(runs), 0.45, kTol);
  // the gap clips at the threshold and pools all runs
  EXPECT_NEAR(AggregateOptimalityGap({{1.0, 0.5}, {0.8, 1.0}}), 0.175, kTol);
  // P(improvement) averages per-task values: task 1 gives 1, task 2 gives 0.5
  EXPECT_NEAR(AggregateProbabilityOfImprovement({{1.0}, {0.3}}, {{0.0}, {0.3}}), 0.75, kTol);
}

TEST(Stats, ScoreDistributionIsStrictlyAbove) {
  const std::vector<double> taus = {0.0, 0.5, 0.99, 1.0};
  EXPECT_EQ(ScoreDistribution({{0.5, 0.5}, {1.0}}, taus),
            (std::vector<double>{1.0, 1.0 / 3.0, 1.0 / 3.0, 0.0}));
}

TEST(Stats, SummaryOfOneRunHasNoStd) {
  const TaskMethodSummary s = Summarize(std::vector<double>{0.4});
  EXPECT_EQ(s.n, 1);
  EXPECT_EQ(s.mean, 0.4);
  EXPECT_TRUE(std::isnan(s.std));
  EXPECT_EQ(s.p5, 0.4);
  EXPECT_EQ(s.p95, 0.4);
}

// --- the bootstrap -----------------------------------------------------------------------------

ResultsTable Table(const std::string& csv) { return ParseResultsCsv(csv, "test.csv"); }

TEST(Stats, BootstrapMemoryIsCheckedBeforeAllocating) {
  // 300 methods: 89700 pairs x 10^7 reps of 8 bytes, about 7 TB
  std::string csv = "task,method,seed,success_rate\n";
  for (int m = 0; m < 300; ++m) csv += "a,m" + std::to_string(m) + ",0,0.5\n";
  StatsOptions o;
  o.reps = 10000000;
  try {
    ComputeStats(Table(csv), o);
    ADD_FAILURE() << "no error";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "the bootstrap (--reps 10000000 x (4 x 300 methods + 89700 pairs)"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(" TB, more than the "), std::string::npos) << e.what();
  }
}

TEST(Stats, BootstrapOfSingleRunsIsAPoint) {
  // one run per task: every resample equals the data, so every CI collapses onto its estimate
  const ResultsTable t =
      Table("task,method,seed,success_rate\na,x,0,0.3\nb,x,0,0.7\na,y,0,0.3\nb,y,0,0.2\n");
  StatsOptions o;
  o.reps = 200;
  o.profile_reps = 50;
  const StatsReport r = ComputeStats(t, o);
  for (const MethodAggregate& a : r.aggregate) {
    EXPECT_EQ(a.iqm_ci.low, a.iqm);
    EXPECT_EQ(a.iqm_ci.high, a.iqm);
    EXPECT_EQ(a.mean_ci.low, a.mean);
    EXPECT_EQ(a.median_ci.high, a.median);
    EXPECT_EQ(a.optimality_gap_ci.low, a.optimality_gap);
  }
  EXPECT_NEAR(r.aggregate[0].iqm, 0.5, kTol);
  EXPECT_NEAR(r.aggregate[0].optimality_gap, 0.5, kTol);
  ASSERT_EQ(r.improvements.size(), 2u);          // x over y and y over x
  EXPECT_NEAR(r.improvements[0].p, 0.75, kTol);  // task a ties, task b x wins
  EXPECT_NEAR(r.improvements[0].ci.low, 0.75, kTol);
  EXPECT_NEAR(r.improvements[1].p, 0.25, kTol);
  EXPECT_EQ(r.profiles[0].ci_low, r.profiles[0].fraction);
  EXPECT_EQ(r.profiles[0].ci_high, r.profiles[0].fraction);
}

TEST(Stats, BootstrapOfTwoRunsSpansTheirRange) {
  // runs {0, 1}: a resample's mean is 0, 1/2 or 1 with probability 1/4, 1/2, 1/4, so the 2.5th
  // and 97.5th percentiles are 0 and 1 (the chance that 5000 reps miss either end is 2e-625)
  const ResultsTable t = Table("task,method,seed,success_rate\na,x,0,0\na,x,1,1\n");
  StatsOptions o;
  o.reps = 5000;
  o.profile_reps = 100;
  const StatsReport r = ComputeStats(t, o);
  EXPECT_EQ(r.aggregate[0].mean_ci.low, 0.0);
  EXPECT_EQ(r.aggregate[0].mean_ci.high, 1.0);
  EXPECT_TRUE(r.improvements.empty());
}

TEST(Stats, IdenticalMethodsGiveOneHalf) {
  std::string csv = "task,method,seed,success_rate\n";
  const double v[2][6] = {{0.1, 0.5, 0.5, 0.8, 0.9, 1.0}, {0.3, 0.3, 0.6, 0.7, 0.2, 0.95}};
  for (int t = 0; t < 2; ++t) {
    for (int s = 0; s < 6; ++s) {
      for (const char* m : {"a", "b"}) {
        csv += "task" + std::to_string(t) + "," + m + "," + std::to_string(s) + "," +
               std::to_string(v[t][s]) + "\n";
      }
    }
  }
  StatsOptions o;
  o.reps = 20000;
  o.profile_reps = 100;
  const StatsReport r = ComputeStats(Table(csv), o);
  ASSERT_EQ(r.improvements.size(), 2u);
  for (const Improvement& i : r.improvements) {
    EXPECT_EQ(i.p, 0.5);
    // the bootstrap distribution of P(a > b) for a = b is symmetric about 1/2
    EXPECT_LT(i.ci.low, 0.5);
    EXPECT_GT(i.ci.high, 0.5);
    EXPECT_NEAR(i.ci.low + i.ci.high, 1.0, 0.03);
  }
  // same data, so the same point estimates for both
  EXPECT_EQ(r.aggregate[0].iqm, r.aggregate[1].iqm);
}

// --- the fixture, against SciPy/NumPy -----------------------------------------------------------
//
// Expected values were computed from tests/data/stats/fixture.csv with /usr/bin/python3 (NumPy
// 1.24.2, SciPy 1.10.1) through benchmarks/stats_reference.py's point_estimates: np.mean,
// np.std(ddof=1), np.percentile (linear), scipy.stats.trim_mean(pooled, 0.25) (15 pooled runs:
// int(3.75) = 3 cut from each end), np.median of task means, 1 - mean(min(x, 1)),
// scipy.stats.mannwhitneyu(x, y, alternative='greater').statistic / (n_x n_y) averaged over tasks
// (rliable's probability_of_improvement), and np.mean(pooled > tau) on np.linspace(0, 1, 101).

StatsReport FixtureReport(const std::string& baseline, int reps, std::uint64_t seed) {
  StatsOptions o;
  o.baseline = baseline;
  o.reps = reps;
  o.profile_reps = 2000;
  o.seed = seed;
  return ComputeStats(ReadResultsCsv(TDES_TEST_DATA_DIR "/stats/fixture.csv"), o);
}

TEST(StatsFixture, PerTaskMatchesNumpy) {
  const StatsReport r = FixtureReport("ppo", 10, 0);
  ASSERT_EQ(r.methods, (std::vector<std::string>{"ppo", "gaussian_es", "tdes"}));
  struct Row {
    int t, m;
    double mean, std, min, max, p5, p95;
  };
  const Row rows[] = {
      {0, 0, 0.666, 0.16410362579784762, 0.4, 0.81, 0.444, 0.798},
      {0, 2, 0.798, 0.07328028384224505, 0.71, 0.9, 0.718, 0.886},
      {1, 0, 0.7060000000000001, 0.37239763694201927, 0.1, 1.0, 0.2, 0.99},
      {1, 1, 0.76, 0.331436268383531, 0.2, 1.0, 0.30400000000000005, 0.994},
      {2, 1, 0.5640000000000001, 0.10212737145349426, 0.44, 0.7, 0.45, 0.6819999999999999},
      {2, 2, 0.7140000000000001, 0.05176871642217914, 0.66, 0.79, 0.664, 0.78},
  };
  for (const Row& e : rows) {
    const TaskMethodSummary& s = r.per_task[e.t][e.m];
    EXPECT_EQ(s.n, 5);
    EXPECT_NEAR(s.mean, e.mean, kTol);
    EXPECT_NEAR(s.std, e.std, kTol);
    EXPECT_EQ(s.min, e.min);
    EXPECT_EQ(s.max, e.max);
    EXPECT_NEAR(s.p5, e.p5, kTol);
    EXPECT_NEAR(s.p95, e.p95, kTol);
  }
}

TEST(StatsFixture, AggregatesImprovementAndProfileMatchScipy) {
  const StatsReport r = FixtureReport("ppo", 10, 0);
  const double iqm[] = {0.6455555555555557, 0.6766666666666666, 0.8255555555555556};
  const double mean[] = {0.6326666666666667, 0.6733333333333333, 0.8286666666666668};
  const double median[] = {0.666, 0.696, 0.798};
  const double gap[] = {0.3673333333333333, 0.32666666666666677, 0.17133333333333334};
  for (int m = 0; m < 3; ++m) {
    EXPECT_NEAR(r.aggregate[m].iqm, iqm[m], kTol);
    EXPECT_NEAR(r.aggregate[m].mean, mean[m], kTol);
    EXPECT_NEAR(r.aggregate[m].median, median[m], kTol);
    EXPECT_NEAR(r.aggregate[m].optimality_gap, gap[m], kTol);
  }
  ASSERT_EQ(r.improvements.size(), 2u);
  EXPECT_EQ(r.improvements[0].x, "gaussian_es");
  EXPECT_EQ(r.improvements[0].y, "ppo");
  EXPECT_NEAR(r.improvements[0].p, 0.5666666666666668, kTol);
  EXPECT_EQ(r.improvements[1].x, "tdes");
  EXPECT_NEAR(r.improvements[1].p, 0.8466666666666667, kTol);

  ASSERT_EQ(r.tau.size(), 101u);
  const int at[] = {0, 50, 70, 75, 95, 99, 100};
  const double ppo[] = {
      1.0, 0.7333333333333333, 0.4, 0.26666666666666666, 0.06666666666666667, 0.06666666666666667,
      0.0};
  const double gauss[] = {
      1.0, 0.8, 0.4, 0.26666666666666666, 0.13333333333333333, 0.06666666666666667, 0.0};
  const double tdes[] = {1.0, 1.0, 0.8, 0.6, 0.26666666666666666, 0.06666666666666667, 0.0};
  for (int k = 0; k < 7; ++k) {
    EXPECT_NEAR(r.profiles[0].fraction[at[k]], ppo[k], kTol) << "tau index " << at[k];
    EXPECT_NEAR(r.profiles[1].fraction[at[k]], gauss[k], kTol) << "tau index " << at[k];
    EXPECT_NEAR(r.profiles[2].fraction[at[k]], tdes[k], kTol) << "tau index " << at[k];
  }
}

TEST(StatsFixture, AllOrderedPairsWithoutBaseline) {
  const StatsReport r = FixtureReport("", 10, 0);
  ASSERT_EQ(r.improvements.size(), 6u);
  const struct {
    const char *x, *y;
    double p;
  } expected[] = {
      {"ppo", "gaussian_es", 0.4333333333333333}, {"ppo", "tdes", 0.15333333333333335},
      {"gaussian_es", "ppo", 0.5666666666666668}, {"gaussian_es", "tdes", 0.19999999999999998},
      {"tdes", "ppo", 0.8466666666666667},        {"tdes", "gaussian_es", 0.7999999999999999}};
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(r.improvements[k].x, expected[k].x);
    EXPECT_EQ(r.improvements[k].y, expected[k].y);
    EXPECT_NEAR(r.improvements[k].p, expected[k].p, kTol);
  }
}

TEST(StatsFixture, SameSeedSameIntervalsOtherSeedOthers) {
  const nlohmann::ordered_json a = ToJson(FixtureReport("ppo", 3000, 7));
  const nlohmann::ordered_json b = ToJson(FixtureReport("ppo", 3000, 7));
  const nlohmann::ordered_json c = ToJson(FixtureReport("ppo", 3000, 8));
  EXPECT_EQ(a.dump(), b.dump());
  EXPECT_NE(a["aggregate"].dump(), c["aggregate"].dump());
  EXPECT_EQ(a["per_task"].dump(), c["per_task"].dump());
}

TEST(StatsFixture, IntervalsDoNotDependOnRowOrderOrOtherMethods) {
  // the fixture's rows reversed, minus gaussian_es: ppo and tdes keep bit-identical intervals
  const ResultsTable full = ReadResultsCsv(TDES_TEST_DATA_DIR "/stats/fixture.csv");
  std::string csv = "task,method,seed,success_rate\n";
  for (std::size_t t = full.tasks.size(); t-- > 0;) {
    for (std::size_t m : {2u, 0u}) {
      for (std::size_t s = full.scores[t][m].size(); s-- > 0;) {
        char buf[128];
        std::snprintf(buf, sizeof(buf), "%s,%s,%lld,%.17g\n", full.tasks[t].c_str(),
                      full.methods[m].c_str(), static_cast<long long>(full.seeds[t][m][s]),
                      full.scores[t][m][s]);
        csv += buf;
      }
    }
  }
  StatsOptions o;
  o.reps = 2000;
  o.profile_reps = 200;
  o.seed = 3;
  const StatsReport a = ComputeStats(full, o);
  const StatsReport b = ComputeStats(Table(csv), o);
  ASSERT_EQ(b.methods, (std::vector<std::string>{"tdes", "ppo"}));
  for (const auto& [ia, ib] : {std::pair{0, 1}, std::pair{2, 0}}) {
    EXPECT_EQ(a.aggregate[ia].iqm_ci.low, b.aggregate[ib].iqm_ci.low);
    EXPECT_EQ(a.aggregate[ia].iqm_ci.high, b.aggregate[ib].iqm_ci.high);
    EXPECT_EQ(a.aggregate[ia].mean_ci.low, b.aggregate[ib].mean_ci.low);
    EXPECT_EQ(a.aggregate[ia].optimality_gap_ci.high, b.aggregate[ib].optimality_gap_ci.high);
    EXPECT_EQ(a.profiles[ia].ci_low, b.profiles[ib].ci_low);
  }
}

TEST(StatsFixture, IntervalsConvergeToALongNumpyBootstrap) {
  // Reference intervals: benchmarks/stats_reference.py's bootstrap() on the fixture with 10^6
  // reps (NumPy default_rng(12345)). The bootstrap distributions are discrete (P(improvement)
  // moves in steps of 1/150 here), so at 50000 reps tdes must land within 0.015 of them, against
  // interval widths of 0.05 to 0.4.
  const StatsReport r = FixtureReport("ppo", 50000, 0);
  const struct {
    int m;
    Interval iqm, mean;
  } ref[] = {
      {0, {0.5244444444444445, 0.74}, {0.514, 0.7326666666666667}},
      {2, {0.79, 0.8599999999999999}, {0.8053333333333333, 0.8533333333333332}},
  };
  for (const auto& e : ref) {
    EXPECT_NEAR(r.aggregate[e.m].iqm_ci.low, e.iqm.low, 0.015);
    EXPECT_NEAR(r.aggregate[e.m].iqm_ci.high, e.iqm.high, 0.015);
    EXPECT_NEAR(r.aggregate[e.m].mean_ci.low, e.mean.low, 0.015);
    EXPECT_NEAR(r.aggregate[e.m].mean_ci.high, e.mean.high, 0.015);
  }
  EXPECT_NEAR(r.improvements[1].ci.low, 0.6866666666666666, 0.015);
  EXPECT_NEAR(r.improvements[1].ci.high, 0.9733333333333333, 0.015);
}

TEST(StatsFixture, SeedToSeedSpreadShrinksWithReps) {
  // the interval ends of independent bootstraps scatter like 1/sqrt(reps): 100x the reps must
  // cut the spread by well over 3x (10x expected)
  auto spread = [](int reps) {
    double lo_min = 1, lo_max = 0;
    for (std::uint64_t seed = 0; seed < 6; ++seed) {
      const double lo = FixtureReport("ppo", reps, seed).aggregate[0].iqm_ci.low;
      lo_min = std::min(lo_min, lo);
      lo_max = std::max(lo_max, lo);
    }
    return lo_max - lo_min;
  };
  const double coarse = spread(200), fine = spread(20000);
  EXPECT_GT(coarse, 3.0 * fine) << "coarse " << coarse << " fine " << fine;
}

TEST(StatsFixture, JsonHasTheDesignKeys) {
  const nlohmann::ordered_json j = ToJson(FixtureReport("ppo", 100, 0));
  for (const char* k : {"per_task", "aggregate", "probability_of_improvement",
                        "performance_profile", "reps", "seed", "confidence"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  for (const char* k : {"n", "mean", "std", "min", "max", "p5", "p95"}) {
    EXPECT_TRUE(j["per_task"]["lift_cube"]["ppo"].contains(k)) << k;
  }
  for (const char* k : {"iqm", "iqm_ci", "mean", "mean_ci", "median", "median_ci", "optimality_gap",
                        "optimality_gap_ci"}) {
    EXPECT_TRUE(j["aggregate"]["tdes"].contains(k)) << k;
  }
  EXPECT_EQ(j["aggregate"]["tdes"]["iqm_ci"].size(), 2u);
  const auto& p = j["probability_of_improvement"][0];
  for (const char* k : {"x", "y", "p", "ci"}) EXPECT_TRUE(p.contains(k)) << k;
  EXPECT_EQ(j["performance_profile"]["tau"].size(), 101u);
  for (const char* k : {"fraction", "ci_low", "ci_high"}) {
    EXPECT_EQ(j["performance_profile"]["ppo"][k].size(), 101u) << k;
  }
  EXPECT_EQ(j["reps"], 100);
}

TEST(StatsFixture, MarkdownHasBothPaperTables) {
  const std::string md = ToMarkdown(FixtureReport("ppo", 100, 0));
  EXPECT_NE(md.find("| Task | ppo | gaussian_es | tdes |"), std::string::npos);
  EXPECT_NE(md.find("| lift_cube | 66.6% ± 16.4% | 69.6% ± 12.1% | **79.8% ± 7.3%** |"),
            std::string::npos);
  EXPECT_NE(md.find("| Method | IQM (95% CI) | Mean (95% CI) | P(Improvement vs ppo) |"),
            std::string::npos);
  EXPECT_NE(md.find("| ppo | 64.6% ("), std::string::npos);
  EXPECT_NE(md.find("| -- |"), std::string::npos);
}

TEST(Stats, BadOptionsAreUsageErrors) {
  const ResultsTable t = Table("task,method,seed,success_rate\na,x,0,0.3\n");
  StatsOptions o;
  o.reps = 0;
  EXPECT_THROW(ComputeStats(t, o), UsageError);
  o = {};
  o.confidence = 1.0;
  EXPECT_THROW(ComputeStats(t, o), UsageError);
  o = {};
  o.baseline = "nope";
  try {
    ComputeStats(t, o);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "--baseline 'nope' is not a method in test.csv (methods: x)");
  }
  EXPECT_THROW(ComputeStats(Table("task,method,seed,success_rate\na,tau,0,0.3\n"), {}), UsageError);
}

}  // namespace
}  // namespace tdes
