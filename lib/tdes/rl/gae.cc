#include "tdes/rl/gae.h"

#include <cmath>
#include <limits>

#include "tdes/core/error.h"

namespace tdes {

void ComputeGae(int steps, int num_envs, const Vector& rewards, const Vector& values,
                const std::vector<std::uint8_t>& terminated,
                const std::vector<std::uint8_t>& truncated, const Vector& timeout_values,
                const Vector& last_values, double gamma, double lam, Vector& advantages,
                Vector& returns) {
  const Eigen::Index n = static_cast<Eigen::Index>(steps) * num_envs;
  if (rewards.size() != n || values.size() != n || timeout_values.size() != n ||
      static_cast<Eigen::Index>(terminated.size()) != n ||
      static_cast<Eigen::Index>(truncated.size()) != n || last_values.size() != num_envs) {
    throw UsageError("ComputeGae: rollout arrays have inconsistent sizes");
  }
  advantages.resize(n);
  returns.resize(n);
  for (int i = 0; i < num_envs; ++i) {
    double next_adv = 0.0;
    double next_value = last_values[i];
    for (int t = steps - 1; t >= 0; --t) {
      const Eigen::Index k = static_cast<Eigen::Index>(t) * num_envs + i;
      double reward = rewards[k];
      if (truncated[k]) reward += gamma * timeout_values[k];
      const double not_done = (terminated[k] || truncated[k]) ? 0.0 : 1.0;
      const double delta = reward + gamma * next_value * not_done - values[k];
      next_adv = delta + gamma * lam * not_done * next_adv;
      advantages[k] = next_adv;
      returns[k] = next_adv + values[k];
      next_value = values[k];
    }
  }
}

void NormalizeAdvantages(Vector& a) {
  if (a.size() < 2) return;
  const double mean = a.mean();
  const double var = (a.array() - mean).square().sum() / static_cast<double>(a.size() - 1);
  a = ((a.array() - mean) / (std::sqrt(var) + 1e-8)).matrix();
}

double ExplainedVariance(const Vector& values, const Vector& returns) {
  const double var_r = (returns.array() - returns.mean()).square().mean();
  if (var_r == 0.0) return std::numeric_limits<double>::quiet_NaN();
  const Vector diff = returns - values;
  const double var_d = (diff.array() - diff.mean()).square().mean();
  return 1.0 - var_d / var_r;
}

}  // namespace tdes
