#include "tdes/nn/policy.h"

#include <cmath>

#include "tdes/core/error.h"

namespace tdes {

Policy::Policy(int obs_dim, int action_dim, const std::vector<int>& hidden, Activation act,
               const std::vector<double>& init_std, bool normalize_observations, double obs_clip)
    : normalizer_(obs_dim, normalize_observations, obs_clip) {
  std::vector<int> sizes = {obs_dim};
  sizes.insert(sizes.end(), hidden.begin(), hidden.end());
  sizes.push_back(action_dim);
  actor_ = Mlp(std::move(sizes), act);
  if (init_std.size() != 1 && init_std.size() != static_cast<std::size_t>(action_dim)) {
    throw UsageError("ppo.init_std: expected 1 or " + std::to_string(action_dim) +
                     " values (the action dimension), got " + std::to_string(init_std.size()));
  }
  log_std_.resize(action_dim);
  for (int j = 0; j < action_dim; ++j)
    log_std_[j] = std::log(init_std[init_std.size() == 1 ? 0 : j]);
}

void Policy::Act(const RowMatrix& raw_obs, RowMatrix& actions, PolicyBuffers& ws) const {
  normalizer_.Normalize(raw_obs, ws.obs);
  actions = actor_.Forward(ws.obs, ws.mlp);
}

void Policy::Sample(const RowMatrix& raw_obs, RowMatrix& actions, Rng& rng, PolicyBuffers& ws,
                    double action_std) const {
  Act(raw_obs, actions, ws);
  for (Eigen::Index i = 0; i < actions.rows(); ++i) {
    for (Eigen::Index j = 0; j < actions.cols(); ++j) {
      const double s = action_std >= 0.0 ? action_std : std::exp(log_std_[j]);
      actions(i, j) += s * rng.Normal();
    }
  }
}

void WritePolicy(const Policy& p, Checkpoint& c) {
  c.obs_dim = p.obs_dim();
  c.action_dim = p.action_dim();
  c.actor.sizes = p.actor().sizes();
  c.actor.activation = ActivationName(p.actor().activation());
  c.actor.params.assign(p.actor().params().data(),
                        p.actor().params().data() + p.actor().num_params());
  c.log_std.assign(p.log_std().data(), p.log_std().data() + p.log_std().size());
  const ObsNormalizer& n = p.normalizer();
  c.normalizer.enabled = n.enabled();
  c.normalizer.frozen = n.frozen();
  c.normalizer.clip = n.clip();
  c.normalizer.count = n.count();
  c.normalizer.mean.assign(n.mean().data(), n.mean().data() + n.dim());
  c.normalizer.var.assign(n.var().data(), n.var().data() + n.dim());
}

Policy PolicyFromCheckpoint(const Checkpoint& c) {
  const std::vector<int>& sizes = c.actor.sizes;
  if (sizes.size() < 2) throw UsageError("checkpoint actor has no layers");
  Policy p(c.obs_dim, c.action_dim, std::vector<int>(sizes.begin() + 1, sizes.end() - 1),
           ParseActivation(c.actor.activation), {1.0}, c.normalizer.enabled, c.normalizer.clip);
  p.parameters() = Eigen::Map<const Vector>(c.actor.params.data(), c.actor.params.size());
  p.log_std() = Eigen::Map<const Vector>(c.log_std.data(), c.log_std.size());
  p.normalizer().SetState(Eigen::Map<const Vector>(c.normalizer.mean.data(), c.obs_dim),
                          Eigen::Map<const Vector>(c.normalizer.var.data(), c.obs_dim),
                          c.normalizer.count, c.normalizer.frozen);
  return p;
}

}  // namespace tdes
