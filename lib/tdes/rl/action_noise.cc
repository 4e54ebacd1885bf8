#include "tdes/rl/action_noise.h"

#include <cmath>

#include "tdes/core/error.h"

namespace tdes {

ActionNoise::ActionNoise(int num_envs, int action_dim, const std::vector<double>& correlation)
    : rho_(Eigen::ArrayXd::Zero(action_dim)), noise_(RowMatrix::Zero(num_envs, action_dim)) {
  if (correlation.size() == 1) {
    rho_.setConstant(correlation[0]);
  } else if (!correlation.empty()) {
    if (static_cast<int>(correlation.size()) != action_dim) {
      throw UsageError("ppo.noise_correlation: expected 1 or " + std::to_string(action_dim) +
                       " values (the action dimension), got " + std::to_string(correlation.size()));
    }
    rho_ = Eigen::Map<const Eigen::ArrayXd>(correlation.data(), action_dim);
  }
  for (int j = 0; j < action_dim; ++j) {
    if (!(rho_[j] >= 0.0 && rho_[j] <= 1.0)) {
      throw UsageError("ppo.noise_correlation: expected values in [0, 1], got " +
                       std::to_string(rho_[j]));
    }
  }
  innovation_ = (1.0 - rho_.square()).sqrt();
  correlated_ = (rho_ > 0.0).any();
}

const RowMatrix& ActionNoise::Next(Rng& rng, const std::vector<int>& episode_step) {
  for (Eigen::Index i = 0; i < noise_.rows(); ++i) {
    const bool restart = episode_step[i] == 0;
    for (Eigen::Index j = 0; j < noise_.cols(); ++j) {
      const double xi = rng.Normal();
      noise_(i, j) = restart || rho_[j] == 0.0 ? xi : rho_[j] * noise_(i, j) + innovation_[j] * xi;
    }
  }
  return noise_;
}

}  // namespace tdes
