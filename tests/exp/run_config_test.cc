// CheckRunConfig: the task checks and es.method's, which core leaves to the layers that know
// tasks and perturbation laws.
#include "tdes/exp/run_config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tdes/core/error.h"
#include "tdes/es/perturbation.h"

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

}  // namespace
}  // namespace tdes
