#include "tdes/es/refiner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "es/analytic_fitness.h"
#include "tdes/core/error.h"

namespace tdes {
namespace {

using testing::AnalyticFitness;
using testing::Quadratic;

RefinerOptions QuadraticOptions() {
  RefinerOptions o;
  o.seed = 3;
  o.pairs = 16;
  o.sigma = 0.1;
  o.sigma_decay = 0.9;
  o.sigma_min = 0.02;
  o.optimizer.learning_rate = 0.02;
  return o;
}

std::vector<double> Start(int d) {
  std::vector<double> x(d);
  for (int j = 0; j < d; ++j) x[j] = std::sin(0.7 * j);
  return x;
}

TEST(Refiner, RejectsBadSchedules) {
  AnalyticFitness f(Quadratic);
  auto bad = [&](auto edit) {
    RefinerOptions o = QuadraticOptions();
    edit(o);
    EXPECT_THROW(Refiner(o, Start(4), f), UsageError);
  };
  bad([](RefinerOptions& o) { o.sigma = 0.0; });
  bad([](RefinerOptions& o) { o.sigma_decay = 0.0; });
  bad([](RefinerOptions& o) { o.sigma_decay = 1.01; });
  bad([](RefinerOptions& o) { o.sigma_min = 0.2; });
  bad([](RefinerOptions& o) { o.pairs = 0; });
}

TEST(Refiner, SigmaDecaysToTheFloor) {
  AnalyticFitness f(Quadratic);
  Refiner r(QuadraticOptions(), Start(8), f);
  double expect = 0.1;
  for (int t = 0; t < 30; ++t) {
    const GenerationResult g = r.Step();
    EXPECT_DOUBLE_EQ(g.sigma, expect);
    expect = std::max(0.9 * expect, 0.02);
  }
  EXPECT_DOUBLE_EQ(r.sigma(), 0.02);
}

TEST(Refiner, LearningRateCanFollowSigma) {
  AnalyticFitness f(Quadratic);
  RefinerOptions o = QuadraticOptions();
  o.learning_rate_follows_sigma = true;
  Refiner r(o, Start(8), f);
  for (int t = 0; t < 30; ++t) {
    const GenerationResult g = r.Step();
    EXPECT_DOUBLE_EQ(g.learning_rate, 0.02 * g.sigma / 0.1) << t;
    // the step taken is that rate times the estimate (sgd, no weight decay)
    EXPECT_NEAR(g.update_norm, g.learning_rate * g.gradient_norm, 1e-12 * g.update_norm) << t;
  }
  EXPECT_DOUBLE_EQ(r.Step().learning_rate, 0.02 * 0.02 / 0.1);  // at the floor

  o.learning_rate_follows_sigma = false;
  Refiner constant(o, Start(8), f);
  for (int t = 0; t < 5; ++t) EXPECT_EQ(constant.Step().learning_rate, 0.02);
}

TEST(Refiner, StopsBeforeTheBudgetIsExceeded) {
  AnalyticFitness f(Quadratic, 10);
  RefinerOptions o = QuadraticOptions();
  o.step_budget = 1000;  // 32 candidates x 10 steps = 320 per generation: 3 generations fit
  Refiner r(o, Start(8), f);
  int generations = 0;
  while (r.CanStep()) {
    r.Step();
    ++generations;
  }
  EXPECT_EQ(generations, 3);
  EXPECT_EQ(r.env_steps(), 960);
  EXPECT_EQ(f.calls(), 96);
}

TEST(Refiner, ImprovesQuadraticWithSgdAndAdam) {
  for (auto kind : {EsOptimizerKind::kSgd, EsOptimizerKind::kAdam}) {
    for (const char* law : {"triangular", "gaussian", "beta", "raised_cosine"}) {
      AnalyticFitness f(Quadratic);
      RefinerOptions o = QuadraticOptions();
      o.law = PerturbationLaw::FromName(law);
      o.optimizer.kind = kind;
      o.optimizer.learning_rate = kind == EsOptimizerKind::kAdam ? 0.02 : 0.005;
      Refiner r(o, Start(20), f);
      const double before = Quadratic(r.theta());
      for (int t = 0; t < 100; ++t) r.Step();
      EXPECT_GT(Quadratic(r.theta()), 0.3 * before)
          << law << " " << EsOptimizerName(kind);  // f <= 0
    }
  }
}

TEST(Refiner, DeterministicForAnySeedRunAndThreadCount) {
  auto run = [](std::uint64_t seed, int threads) {
    AnalyticFitness f(Quadratic);
    RefinerOptions o = QuadraticOptions();
    o.seed = seed;
    o.threads = threads;
    Refiner r(o, Start(5000), f);
    for (int t = 0; t < 5; ++t) r.Step();
    return std::vector<double>(r.theta().begin(), r.theta().end());
  };
  const auto a = run(1, 1);
  EXPECT_EQ(a, run(1, 1));
  EXPECT_EQ(a, run(1, 2));
  EXPECT_EQ(a, run(1, 3));
  EXPECT_NE(a, run(2, 1));
}

TEST(Refiner, ResumeFromSavedStateMatchesAnUninterruptedRun) {
  for (auto kind : {EsOptimizerKind::kSgd, EsOptimizerKind::kAdam}) {
    RefinerOptions o = QuadraticOptions();
    o.optimizer.kind = kind;
    AnalyticFitness f(Quadratic);
    Refiner straight(o, Start(30), f);
    for (int t = 0; t < 10; ++t) straight.Step();

    Refiner first(o, Start(30), f);
    for (int t = 0; t < 4; ++t) first.Step();
    const RefinerState saved = first.Save();
    Refiner second(o, Start(30), f);
    second.Restore(saved);
    for (int t = 0; t < 6; ++t) second.Step();
    EXPECT_EQ(std::vector<double>(second.theta().begin(), second.theta().end()),
              std::vector<double>(straight.theta().begin(), straight.theta().end()));
    EXPECT_EQ(second.sigma(), straight.sigma());
    EXPECT_EQ(second.generation(), 10);
  }
}

// a communicator that splits the population over pretend ranks and gathers by hand
TEST(Refiner, RankSharesCoverThePopulationOnce) {
  for (int ranks = 1; ranks <= 5; ++ranks) {
    int covered = 0;
    for (int r = 0; r < ranks; ++r) {
      const Share s = ShareOf(13, r, ranks);
      EXPECT_EQ(s.begin, covered);
      covered = s.end;
    }
    EXPECT_EQ(covered, 13);
  }
}

}  // namespace
}  // namespace tdes
