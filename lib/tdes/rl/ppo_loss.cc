#include "tdes/rl/ppo_loss.h"

#include <algorithm>
#include <cmath>

#include "tdes/nn/gaussian.h"

namespace tdes {

PpoLossStats PpoLossAndGradient(const ActorCritic& net, const PpoBatch& b,
                                const PpoLossOptions& o, Vector& grad, PpoLossBuffers& ws) {
  const Policy& policy = net.policy();
  const Vector& log_std = policy.log_std();
  const Eigen::Index m = b.obs.rows();
  const Eigen::Index k = policy.action_dim();
  const double inv_m = 1.0 / static_cast<double>(m);
  grad.setZero(net.num_trainable());

  const RowMatrix& mean = policy.actor().Forward(b.obs, ws.actor);
  GaussianLogProb(mean, log_std, b.actions, ws.log_prob);
  GaussianKl(b.old_mean, b.old_log_std, mean, log_std, ws.kl);

  // surrogate: dL/dlogp_i = -A_i r_i / m where the unclipped branch is the max, else 0
  const Eigen::ArrayXd inv_var = (-2.0 * log_std.array()).exp();
  ws.d_mean.resize(m, k);
  Vector d_log_std = Vector::Zero(k);
  double surrogate = 0.0;
  Eigen::Index clipped = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double ratio = std::exp(ws.log_prob[i] - b.old_log_prob[i]);
    const double adv = b.advantages[i];
    const double s1 = -adv * ratio;
    const double s2 = -adv * std::clamp(ratio, 1.0 - o.clip, 1.0 + o.clip);
    surrogate += std::max(s1, s2);
    if (std::abs(ratio - 1.0) > o.clip) ++clipped;
    const double g = s1 >= s2 ? -adv * ratio * inv_m : 0.0;
    for (Eigen::Index j = 0; j < k; ++j) {
      const double diff = b.actions(i, j) - mean(i, j);
      ws.d_mean(i, j) = g * diff * inv_var[j];
      d_log_std[j] += g * (diff * diff * inv_var[j] - 1.0);
    }
  }
  // entropy is sum(log_std) + const, so its gradient is one per dim
  d_log_std.array() -= o.entropy_coef;

  const RowMatrix& value = net.critic().Forward(b.obs, ws.critic);
  ws.d_value.resize(m, 1);
  double value_loss = 0.0;
  for (Eigen::Index i = 0; i < m; ++i) {
    const double v = value(i, 0);
    const double r = b.returns[i];
    double dv;
    if (o.value_clip) {
      const double delta = v - b.old_values[i];
      const double vc = b.old_values[i] + std::clamp(delta, -o.clip, o.clip);
      const double l1 = (v - r) * (v - r);
      const double l2 = (vc - r) * (vc - r);
      value_loss += std::max(l1, l2);
      dv = l1 >= l2 ? 2.0 * (v - r) : (std::abs(delta) <= o.clip ? 2.0 * (vc - r) : 0.0);
    } else {
      value_loss += (v - r) * (v - r);
      dv = 2.0 * (v - r);
    }
    ws.d_value(i, 0) = o.value_coef * dv * inv_m;
  }

  policy.actor().Backward(ws.actor, ws.d_mean,
                          grad.segment(net.actor_offset(), policy.num_parameters()));
  grad.segment(net.log_std_offset(), k) = d_log_std;
  net.critic().Backward(ws.critic, ws.d_value,
                        grad.segment(net.critic_offset(), net.critic().num_params()));

  PpoLossStats s;
  s.surrogate = surrogate * inv_m;
  s.value_loss = value_loss * inv_m;
  s.entropy = GaussianEntropy(log_std);
  s.loss = s.surrogate + o.value_coef * s.value_loss - o.entropy_coef * s.entropy;
  s.kl = ws.kl.mean();
  s.clip_fraction = static_cast<double>(clipped) * inv_m;
  return s;
}

}  // namespace tdes
