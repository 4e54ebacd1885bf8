// CheckRunConfig: the task checks and es.method's, which core leaves to the layers that know
// tasks and perturbation laws.
#include "tdes/exp/run_config.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "address_limit.h"
#include "tdes/core/error.h"
#include "tdes/es/perturbation.h"
#include "tdes/eval/evaluate.h"

namespace tdes {
namespace {

std::string ErrorOf(const std::string& yaml, const std::vector<std::string>& sets = {}) {
  try {
    ParseConfig(yaml, "test.yaml", sets, CheckRunConfig);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(RunConfig, EveryLawIsAnEsMethodAndItsNameReadsAsTheMethod) {
  const std::vector<std::string> laws = PerturbationLaw::Names();
  const std::vector<std::string> methods = PerturbationLaw::MethodNames();
  ASSERT_EQ(laws.size(), methods.size());
  ASSERT_GE(laws.size(), 3u);
  for (std::size_t i = 0; i < laws.size(); ++i) {
    for (const std::string& name : {methods[i], laws[i]}) {
      const Config c =
          ParseConfig("task: reach\nes: {method: " + name + "}\n", "t", {}, CheckRunConfig);
      EXPECT_EQ(c.es.method, methods[i]) << name;
      // the method selects its own law
      EXPECT_EQ(PerturbationLaw::FromName(c.es.method).name(), laws[i]);
    }
  }
  EXPECT_EQ(ParseConfig("task: reach\n", "t", {"es.method=triangular"}, CheckRunConfig).es.method,
            "tdes");
}

TEST(RunConfig, AnUnknownMethodIsNamedAtItsLineWithTheMethods) {
  EXPECT_EQ(ErrorOf("task: reach\nes:\n  method: cauchy\n"),
            "test.yaml:3:11: es.method: expected one of tdes, gaussian, gaussian_matched, uniform, "
            "truncated_gaussian, beta, raised_cosine, got 'cauchy'");
  EXPECT_NE(ErrorOf("task: reach\n", {"es.method=cauchy"}).find("--set es.method=cauchy"),
            std::string::npos);
  // the task is checked too
  EXPECT_NE(ErrorOf("task: nope\n").find("task"), std::string::npos);
  EXPECT_EQ(ErrorOf("task: reach\n"), "");
}

TEST(RunConfig, ShippedConfigsPassTheToolsCheck) {
  const std::filesystem::path dir = std::filesystem::path(TDES_SOURCE_DIR) / "configs";
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(LoadConfig(entry.path(), {}, CheckRunConfig)) << entry.path();
  }
}

// an evaluation's memory is checked with the config, naming eval.episodes, before a run folder
// exists (100000000 episodes passed and the first periodic evaluation died of bad_alloc)
TEST(RunConfig, EvalEpisodesPastTheMemoryLimitAreRefusedWithTheKey) {
  EXPECT_EQ(ErrorOf("task: reach\neval: {episodes: 1000}\n"), "");
  // 24 bytes an episode: 2.4 GB at the key's bound of 1e8, past the 1 GB budget of a process
  // limited to 2 GB of address space
  const auto refused_under_a_limit = [] {
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max = rlim_t{2} << 30;
    setrlimit(RLIMIT_AS, &limit);
    const std::string e = ErrorOf("task: reach\n", {"eval.episodes=100000000"});
    const bool named = e.find(
                           "--set eval.episodes=100000000: eval.episodes: an evaluation of "
                           "100000000 episodes needs about 2.4 GB, more than the 1.1 GB") == 0;
    std::_Exit(named ? 3 : 4);
  };
  if (!kAddressSanitizer) {
    EXPECT_EXIT(refused_under_a_limit(), ::testing::ExitedWithCode(3), "");
  }
  try {
    RequireEvalMemory(std::int64_t{1} << 60, false);
    FAIL();
  } catch (const UsageError& err) {
    EXPECT_NE(std::string(err.what()).find("an evaluation of 1152921504606846976 episodes needs"),
              std::string::npos)
        << err.what();
  }
}

// what a --resume compares: every key outside the free ones, sections or single keys
TEST(RunConfig, ConfigDifferenceSkipsTheFreeKeysAndNamesTheFirstOther) {
  const Config a = ParseConfig("task: reach\n", "a", {}, CheckRunConfig);
  Config b = a;
  EXPECT_EQ(ConfigDifference(a, b, {}), "");
  b.budget.total_env_steps += 1;
  b.ppo.select = "best_validation";
  b.ppo.eval_every = 3;
  EXPECT_EQ(ConfigDifference(a, b, {}), "budget.total_env_steps");
  EXPECT_EQ(ConfigDifference(a, b, {"budget"}), "ppo.eval_every");
  EXPECT_EQ(ConfigDifference(a, b, {"budget", "ppo.eval_every", "ppo.select"}), "");
  b.es.sigma = 0.5;
  EXPECT_EQ(ConfigDifference(a, b, {"budget", "ppo"}), "es.sigma");
  // a free key that is no key of the config frees nothing else
  EXPECT_EQ(ConfigDifference(a, b, {"budget", "ppo", "es.sigma.x", "nope"}), "es.sigma");
}

}  // namespace
}  // namespace tdes
