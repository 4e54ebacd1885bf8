#include "tdes/es/policy_fitness.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "address_limit.h"
#include "tdes/core/error.h"
#include "tdes/core/rng.h"
#include "tdes/env/registry.h"
#include "tdes/es/refiner.h"

namespace tdes {
namespace {

Policy SmallReachPolicy(std::uint64_t seed) {
  const TaskSpec& spec = FindTask("reach").spec;
  Policy p(spec.obs_dim, spec.action_dim, {16}, Activation::kElu, {1.0}, false, 10.0);
  Rng rng(seed);
  p.actor().Init(rng);
  return p;
}

struct ReachFixture {
  const TaskEntry& task = FindTask("reach");
  SharedModel model = LoadTaskModel(task);
};

std::vector<double> Params(const Policy& p) {
  return {p.parameters().data(), p.parameters().data() + p.num_parameters()};
}

TEST(PolicyFitness, IdenticalForAnyThreadCountAndCountsEverySteps) {
  ReachFixture f;
  const Policy policy = SmallReachPolicy(1);
  const std::vector<double> theta = Params(policy);
  const NoiseGenerator noise(4, PerturbationLaw(LawKind::kTriangular));
  const Population pop{&noise, 2, theta, 0.05, 3};
  std::vector<std::vector<double>> fit;
  for (int threads : {1, 2}) {
    PolicyFitness fitness(f.task, f.model, policy,
                          {.episodes_per_candidate = 2,
                           .action_std = 0.01,
                           .gamma = 0.99,
                           .seed = 9,
                           .threads = threads});
    std::vector<double> out(6);
    const std::int64_t steps = fitness.Evaluate(pop, 0, 6, out);
    EXPECT_EQ(steps, fitness.MaxSteps(6));  // reach has no early termination
    EXPECT_EQ(steps, 6 * 2 * f.task.spec.episode_steps);
    fit.push_back(out);
    // a sub-range gives the same values as the whole population (rank shares)
    std::vector<double> part(2);
    fitness.Evaluate(pop, 2, 4, part);
    EXPECT_EQ(part[0], out[2]);
    EXPECT_EQ(part[1], out[3]);
  }
  EXPECT_EQ(fit[0], fit[1]);
  // the perturbation matters: the candidates do not all tie
  EXPECT_NE(fit[0][0], fit[0][1]);
}

// PolicyFitnessOptions::curriculum: the refiner ranks under the reward PPO ended on
TEST(PolicyFitness, RanksUnderTheRewardCurriculumWhenAsked) {
  const TaskEntry& task = FindTask("lift_cube");
  const SharedModel model = LoadTaskModel(task);
  Policy policy(task.spec.obs_dim, task.spec.action_dim, {16}, Activation::kElu, {1.0}, false,
                10.0);
  Rng rng(5);
  policy.actor().Init(rng);
  const std::vector<double> theta = Params(policy);
  double ret[2];
  for (const bool curriculum : {false, true}) {
    PolicyFitness fitness(task, model, policy,
                          {.action_std = 0.3, .seed = 9, .threads = 1, .curriculum = curriculum});
    ret[curriculum] = fitness.EvaluateParameters(theta, 0);
  }
  // the same episodes (same actions, same noise) pay the larger penalties
  EXPECT_LT(ret[1], ret[0]);
}

// es.fitness: the discounted return, the undiscounted return, or success with a return tie-break
TEST(PolicyFitness, FitnessKinds) {
  ReachFixture f;
  const Policy policy = SmallReachPolicy(7);
  const std::vector<double> theta = Params(policy);
  const NoiseGenerator noise(4, PerturbationLaw(LawKind::kTriangular));
  const Population pop{&noise, 0, theta, 0.05, 3};
  const int episodes = 2;
  const auto fitness_of = [&](FitnessKind kind, double gamma) {
    PolicyFitness fitness(f.task, f.model, policy,
                          {.kind = kind,
                           .episodes_per_candidate = episodes,
                           .gamma = gamma,
                           .seed = 9,
                           .threads = 2});
    std::vector<double> out(6);
    fitness.Evaluate(pop, 0, 6, out);
    return out;
  };
  const std::vector<double> discounted = fitness_of(FitnessKind::kDiscountedReturn, 0.99);
  const std::vector<double> undiscounted = fitness_of(FitnessKind::kReturn, 0.99);
  EXPECT_EQ(undiscounted, fitness_of(FitnessKind::kDiscountedReturn, 1.0));  // gamma ignored
  EXPECT_NE(undiscounted, discounted);
  const std::vector<double> success = fitness_of(FitnessKind::kSuccess, 0.99);
  constexpr double kPi = 3.14159265358979323846;
  for (int c = 0; c < 6; ++c) {
    // whole successes in steps of 1 / episodes, then a tie-break below half a step
    const double wins = std::floor(success[c] * episodes);
    const double tie = success[c] - wins / episodes;
    EXPECT_GT(tie, 0.0);
    EXPECT_LT(tie, 0.5 / episodes);
    EXPECT_NEAR(tie, (0.5 + std::atan(undiscounted[c]) / kPi) / (2.0 * episodes), 1e-12) << c;
  }
  EXPECT_EQ(ParseFitnessKind("success"), FitnessKind::kSuccess);
  EXPECT_THROW(ParseFitnessKind("returns"), UsageError);
}

TEST(PolicyFitness, PairItemsScoreEachCandidateAndOddRanges) {
  ReachFixture f;
  const Policy policy = SmallReachPolicy(3);
  const std::vector<double> theta = Params(policy);
  const NoiseGenerator noise(6, PerturbationLaw(LawKind::kTriangular));
  const Population pop{&noise, 1, theta, 0.05, 2};
  PolicyFitness fitness(f.task, f.model, policy, {.seed = 4, .threads = 2});
  std::vector<double> all(4), odd(3), x(theta.size());
  fitness.Evaluate(pop, 0, 4, all);
  // each fitness is that of its own candidate (theta + sigma u for even c, minus for odd c)
  for (int c = 0; c < 4; ++c) {
    pop.Candidate(c, x);
    EXPECT_EQ(all[c], fitness.EvaluateParameters(x, 1)) << c;
  }
  // a range starting at a minus candidate (half a pair)
  fitness.Evaluate(pop, 1, 4, odd);
  for (int c = 1; c < 4; ++c) EXPECT_EQ(odd[c - 1], all[c]) << c;
}

TEST(PolicyFitness, CommonRandomNumbersWithinAGenerationOnly) {
  ReachFixture f;
  const Policy policy = SmallReachPolicy(2);
  const std::vector<double> theta = Params(policy);
  PolicyFitness fitness(f.task, f.model, policy, {.seed = 3, .threads = 2});
  // the same parameters in the same generation score the same; another generation differs
  EXPECT_EQ(fitness.EvaluateParameters(theta, 5), fitness.EvaluateParameters(theta, 5));
  EXPECT_NE(fitness.EvaluateParameters(theta, 5), fitness.EvaluateParameters(theta, 6));
}

TEST(PolicyFitness, RejectsAPolicyOfAnotherShape) {
  ReachFixture f;
  Policy wrong(5, 7, {4}, Activation::kElu, {1.0}, false, 10.0);
  EXPECT_THROW(PolicyFitness(f.task, f.model, wrong, {}), UsageError);
  EXPECT_THROW(PolicyFitness(f.task, f.model, SmallReachPolicy(1), {.episodes_per_candidate = 0}),
               UsageError);
}

// the threads' policy copies are checked against the memory budget before any is made: a policy
// of 4.3M parameters is 34 MB, two copies for each of 64 threads 4.4 GB, past the 1.1 GB budget of
// a process limited to 2 GB of address space (a crafted checkpoint died of bad_alloc here)
TEST(PolicyFitness, ThreadCopiesPastTheMemoryLimitAreRefused) {
  ReachFixture f;
  const TaskSpec& spec = f.task.spec;
  const Policy big(spec.obs_dim, spec.action_dim, {2048, 2048}, Activation::kElu, {1.0}, false,
                   10.0);
  EXPECT_NO_THROW(PolicyFitness(f.task, f.model, big, {.threads = 1}));
  const auto refused_under_a_limit = [&] {
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = rlim_t{2} << 30;
    setrlimit(RLIMIT_AS, &limit);
    try {
      PolicyFitness fitness(f.task, f.model, big, {.threads = 64});
    } catch (const UsageError& e) {
      const bool named = std::string(e.what()).find(
                             "ES with 64 threads (two copies of the 4270087-parameter policy "
                             "each) needs about 4.4 GB, more than the 1.1 GB") == 0;
      if (!named) std::fputs(e.what(), stderr);
      std::_Exit(named ? 3 : 4);
    }
    std::_Exit(5);
  };
  if (!kAddressSanitizer) {
    EXPECT_EXIT(refused_under_a_limit(), ::testing::ExitedWithCode(3), "");
  }
}

}  // namespace
}  // namespace tdes
