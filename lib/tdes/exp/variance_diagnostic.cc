#include "tdes/exp/variance_diagnostic.h"

#include <map>
#include <vector>

#include "tdes/core/error.h"
#include "tdes/core/resources.h"
#include "tdes/env/registry.h"
#include "tdes/es/estimator.h"
#include "tdes/es/noise.h"
#include "tdes/es/policy_fitness.h"
#include "tdes/es/refine_config.h"

namespace tdes {
namespace {

using json = nlohmann::json;
using Estimates = std::vector<std::vector<double>>;  // [estimate][coordinate]

// the per-coordinate variance over the estimates (ddof 1), averaged over coordinates
double MeanVariance(const Estimates& g) {
  const int estimates = static_cast<int>(g.size());
  const std::size_t d = g[0].size();
  double var_sum = 0.0;
  for (std::size_t j = 0; j < d; ++j) {
    double mean = 0.0;
    for (int k = 0; k < estimates; ++k) mean += g[k][j];
    mean /= estimates;
    double v = 0.0;
    for (int k = 0; k < estimates; ++k) v += (g[k][j] - mean) * (g[k][j] - mean);
    var_sum += v / (estimates - 1);
  }
  return var_sum / static_cast<double>(d);
}

// the cosine between two estimates, averaged over every pair
double MeanPairCosine(const Estimates& g) {
  double cos_sum = 0.0;
  int cos_n = 0;
  for (std::size_t a = 0; a < g.size(); ++a) {
    for (std::size_t b = a + 1; b < g.size(); ++b) {
      cos_sum += Cosine(g[a], g[b]);
      ++cos_n;
    }
  }
  return cos_sum / cos_n;
}

double MeanNorm(const Estimates& g) {
  double s = 0.0;
  for (const auto& e : g) s += Norm(e);
  return s / static_cast<double>(g.size());
}

}  // namespace

json DiagnoseVariance(const Config& cfg, const Checkpoint& ckpt, const std::string& name,
                      int estimates) {
  if (estimates < 2) {
    throw UsageError("--diagnose-variance K needs K >= 2, got " + std::to_string(estimates));
  }
  CheckCheckpointMatchesConfig(ckpt, cfg, name);
  RequireMemory(8.0 * estimates * static_cast<double>(ckpt.actor.params.size()),
                "--diagnose-variance " + std::to_string(estimates) + " (estimates of " +
                    std::to_string(ckpt.actor.params.size()) + " parameters)");
  const RefinerOptions base = RefinerOptionsFromConfig(cfg);
  const TaskEntry& task = FindTask(cfg.task);
  const SharedModel model = LoadTaskModel(task);
  const Policy policy = FrozenPolicy(ckpt);
  PolicyFitness fitness(task, model, policy, FitnessOptionsFromConfig(cfg, ckpt));
  const std::vector<double> theta(policy.parameters().data(),
                                  policy.parameters().data() + policy.num_parameters());
  const std::size_t d = theta.size();
  const int m = base.pairs;

  json laws = json::object();
  std::map<std::string, double> mean_variance;
  std::vector<double> fit(2 * m), scores(2 * m), w(m);
  std::vector<std::vector<double>> g(estimates, std::vector<double>(d));
  for (const std::string& law_name : PerturbationLaw::Names()) {
    const NoiseGenerator noise(base.seed,
                               PerturbationLaw::FromName(law_name, LawParamsFromConfig(cfg)));
    for (int k = 0; k < estimates; ++k) {
      Population pop{&noise, static_cast<std::uint64_t>(k), theta, base.sigma, m};
      fitness.Evaluate(pop, 0, 2 * m, fit);
      CenteredRanks(fit, scores);
      PairWeights(scores, w);
      EstimateGradient(noise, pop.generation, w, base.sigma, g[k], base.threads);
    }
    mean_variance[law_name] = MeanVariance(g);
    laws[law_name] = {{"mean_variance", mean_variance[law_name]},
                      {"cosine", MeanPairCosine(g)},
                      {"mean_gradient_norm", MeanNorm(g)}};
  }
  for (auto& [law_name, entry] : laws.items()) {
    const double v = mean_variance[law_name];
    entry["reduction_vs_gaussian"] = 1.0 - v / mean_variance["gaussian"];
    entry["reduction_vs_gaussian_matched"] = 1.0 - v / mean_variance["gaussian_matched"];
  }
  return {{"format", "tdes-variance-diagnostic"},
          {"task", cfg.task},
          {"checkpoint", name},
          {"sigma", base.sigma},
          {"pairs", m},
          {"estimates", estimates},
          {"parameters", d},
          {"fitness_shaping", "centered_ranks"},
          {"episodes_per_candidate", cfg.es.episodes_per_candidate},
          {"action_std", cfg.es.action_std},
          {"beta_alpha", cfg.es.beta},
          {"truncated_std", cfg.es.truncated_std},
          {"laws", laws}};
}

}  // namespace tdes
