// es.truncated_std: validated like es.beta, and the law tdes-refine samples (--sample-noise,
// --diagnose-variance, refinement) has the variance of the configured std.
#include "tdes/es/refine_config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tdes/core/config.h"
#include "tdes/core/error.h"
#include "tdes/env/task_config.h"
#include "tdes/es/perturbation.h"

namespace tdes {
namespace {

std::string ErrorOf(const std::string& yaml) {
  try {
    ParseConfig(yaml, "test.yaml", {}, CheckTaskConfig);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(RefineConfig, TruncatedStdMustBePositiveAndFinite) {
  for (const char* bad : {"0", "-0.5", ".inf", ".nan", "wide"}) {
    const std::string err = ErrorOf(std::string("task: reach\nes: {truncated_std: ") + bad + "}\n");
    EXPECT_NE(err.find("es.truncated_std"), std::string::npos) << bad << ": " << err;
  }
  EXPECT_EQ(ErrorOf("task: reach\nes: {method: truncated_gaussian, truncated_std: 0.25}\n"), "");
}

TEST(RefineConfig, TruncatedStdRoundTripsAndReachesTheLaw) {
  const Config c =
      ParseConfig("task: reach\nes: {truncated_std: 0.3}\n", "test.yaml", {}, CheckTaskConfig);
  EXPECT_EQ(ParseConfig(ConfigToYaml(c), "back.yaml", {}, CheckTaskConfig).es.truncated_std, 0.3);
  EXPECT_EQ(ConfigFromJson(ConfigToJson(c), "back.json", CheckTaskConfig).es.truncated_std, 0.3);
  EXPECT_EQ(LawParamsFromConfig(c).truncated_std, 0.3);
  EXPECT_EQ(ParseConfig("task: reach\n", "test.yaml", {}, CheckTaskConfig).es.truncated_std, 0.5);
}

TEST(RefineConfig, SampledVarianceFollowsTruncatedStd) {
  const int n = 200000;
  double previous = 0.0;
  for (const char* s : {"0.2", "0.5", "1.0", "4.0"}) {
    const Config c = ParseConfig(std::string("task: reach\nes: {method: truncated_gaussian, "
                                             "sigma: 0.5, sigma_min: 0.001, truncated_std: ") +
                                     s + "}\n",
                                 "test.yaml", {}, CheckTaskConfig);
    const std::vector<double> x = SampleNoise(c, n);  // sigma * u
    double sum = 0.0, sq = 0.0;
    for (double v : x) {
      sum += v;
      sq += v * v;
    }
    const double mean = sum / n;
    const double var = (sq / n - mean * mean) / (0.5 * 0.5);
    const PerturbationLaw law(LawKind::kTruncatedGaussian, {.truncated_std = std::stod(s)});
    // the sample variance of a bounded law has relative error about sqrt(2 / n) or less
    EXPECT_NEAR(var, law.Variance(), 0.02 * law.Variance()) << s;
    EXPECT_GT(var, previous) << s;  // wider normal, wider truncated law
    previous = var;
  }
  // s = 4 is close to uniform (variance 1/3), s = 0.2 close to N(0, 0.04)
  EXPECT_NEAR(previous, 1.0 / 3.0, 0.03);
}

// --law-density: the exact density of sigma u that plot.py draws, for every law: it integrates to
// one over a bounded law's support (to the mass within 4 sigma otherwise) and is the law's own
TEST(RefineConfig, LawDensityIsTheLawsDensityOfSigmaU) {
  for (const std::string& method : PerturbationLaw::MethodNames()) {
    const Config c = ParseConfig("task: reach\nes: {method: " + method + ", sigma: 0.02}\n", "t",
                                 {}, CheckTaskConfig);
    const nlohmann::json j = LawDensity(c, 4001);
    const PerturbationLaw law = PerturbationLaw::FromName(method);
    EXPECT_EQ(j["format"], "tdes-law-density");
    EXPECT_EQ(j["method"], method);
    EXPECT_EQ(j["law"], law.name());
    EXPECT_EQ(j["bounded"], law.bounded());
    const std::vector<double> x = j["x"], f = j["density"];
    ASSERT_EQ(x.size(), 4001u);
    const double half = law.bounded() ? 0.02 : 0.08;
    EXPECT_DOUBLE_EQ(x.front(), -half) << method;
    EXPECT_DOUBLE_EQ(x.back(), half) << method;
    double area = 0.0;
    for (std::size_t i = 1; i < x.size(); ++i) area += 0.5 * (f[i] + f[i - 1]) * (x[i] - x[i - 1]);
    const double mass = law.bounded() ? 1.0 : law.Cdf(4.0) - law.Cdf(-4.0);
    EXPECT_NEAR(area, mass, 2e-4) << method;
    EXPECT_DOUBLE_EQ(f[2000], law.Density(x[2000] / 0.02) / 0.02) << method;
  }
  const Config c = ParseConfig("task: reach\n", "t", {}, CheckTaskConfig);
  EXPECT_THROW(LawDensity(c, 1), UsageError);
}

}  // namespace
}  // namespace tdes
