#include "tdes/rl/ppo_loss.h"

#include <algorithm>
#include <cmath>

#include "tdes/nn/gaussian.h"

namespace tdes {
namespace {

// loss terms and gradient of rows [r0, r0 + n) of the minibatch, each scaled by 1 / m
void ChunkLoss(const ActorCritic& net, const PpoBatch& b, const PpoLossOptions& o, Eigen::Index r0,
               Eigen::Index n, double inv_m, PpoChunkBuffers& c) {
  const Policy& policy = net.policy();
  const Vector& log_std = policy.log_std();
  const Eigen::Index k = policy.action_dim();
  c.grad.setZero(net.num_trainable());
  c.obs = b.obs.middleRows(r0, n);
  const RowMatrix& mean = policy.actor().Forward(c.obs, c.actor);
  const RowMatrix actions = b.actions.middleRows(r0, n);
  const RowMatrix old_mean = b.old_mean.middleRows(r0, n);
  GaussianLogProb(mean, log_std, actions, c.log_prob);
  GaussianKl(old_mean, b.old_log_std, mean, log_std, c.kl);

  // surrogate: dL/dlogp_i = -A_i r_i / m where the unclipped branch is the max, else 0
  const Eigen::ArrayXd inv_var = (-2.0 * log_std.array()).exp();
  c.d_mean.resize(n, k);
  Eigen::Ref<Vector> d_log_std = c.grad.segment(net.log_std_offset(), k);
  c.surrogate = 0.0;
  c.clipped = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index row = r0 + i;
    const double ratio = std::exp(c.log_prob[i] - b.old_log_prob[row]);
    const double adv = b.advantages[row];
    const double s1 = -adv * ratio;
    const double s2 = -adv * std::clamp(ratio, 1.0 - o.clip, 1.0 + o.clip);
    c.surrogate += std::max(s1, s2);
    if (std::abs(ratio - 1.0) > o.clip) ++c.clipped;
    const double g = s1 >= s2 ? -adv * ratio * inv_m : 0.0;
    for (Eigen::Index j = 0; j < k; ++j) {
      const double diff = actions(i, j) - mean(i, j);
      c.d_mean(i, j) = g * diff * inv_var[j];
      d_log_std[j] += g * (diff * diff * inv_var[j] - 1.0);
    }
  }
  c.kl_sum = c.kl.sum();

  const RowMatrix& value = net.critic().Forward(c.obs, c.critic);
  c.d_value.resize(n, 1);
  c.value_loss = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index row = r0 + i;
    const double v = value(i, 0);
    const double r = b.returns[row];
    double dv;
    if (o.value_clip) {
      const double delta = v - b.old_values[row];
      const double vc = b.old_values[row] + std::clamp(delta, -o.clip, o.clip);
      const double l1 = (v - r) * (v - r);
      const double l2 = (vc - r) * (vc - r);
      c.value_loss += std::max(l1, l2);
      dv = l1 >= l2 ? 2.0 * (v - r) : (std::abs(delta) <= o.clip ? 2.0 * (vc - r) : 0.0);
    } else {
      c.value_loss += (v - r) * (v - r);
      dv = 2.0 * (v - r);
    }
    c.d_value(i, 0) = o.value_coef * dv * inv_m;
  }
  policy.actor().Backward(c.actor, c.d_mean,
                          c.grad.segment(net.actor_offset(), policy.num_parameters()));
  net.critic().Backward(c.critic, c.d_value,
                        c.grad.segment(net.critic_offset(), net.critic().num_params()));
}

}  // namespace

PpoLossStats PpoLossAndGradient(const ActorCritic& net, const PpoBatch& b, const PpoLossOptions& o,
                                Vector& grad, PpoLossBuffers& ws) {
  const Eigen::Index m = b.obs.rows();
  const double inv_m = 1.0 / static_cast<double>(m);
  const int chunks = static_cast<int>((m + kPpoChunkRows - 1) / kPpoChunkRows);
  if (static_cast<int>(ws.chunks.size()) < chunks) ws.chunks.resize(chunks);
#pragma omp parallel for schedule(static) \
    num_threads(std::max(1, o.threads)) if (o.threads > 1 && chunks > 1)
  for (int c = 0; c < chunks; ++c) {
    const Eigen::Index r0 = static_cast<Eigen::Index>(c) * kPpoChunkRows;
    ChunkLoss(net, b, o, r0, std::min<Eigen::Index>(kPpoChunkRows, m - r0), inv_m, ws.chunks[c]);
  }
  // reduce in chunk order
  grad = ws.chunks[0].grad;
  double surrogate = ws.chunks[0].surrogate, value_loss = ws.chunks[0].value_loss;
  double kl = ws.chunks[0].kl_sum;
  long clipped = ws.chunks[0].clipped;
  for (int c = 1; c < chunks; ++c) {
    grad += ws.chunks[c].grad;
    surrogate += ws.chunks[c].surrogate;
    value_loss += ws.chunks[c].value_loss;
    kl += ws.chunks[c].kl_sum;
    clipped += ws.chunks[c].clipped;
  }
  // entropy is sum(log_std) + const, so its gradient is one per dim
  grad.segment(net.log_std_offset(), net.policy().action_dim()).array() -= o.entropy_coef;

  PpoLossStats s;
  s.surrogate = surrogate * inv_m;
  s.value_loss = value_loss * inv_m;
  s.entropy = GaussianEntropy(net.policy().log_std());
  s.loss = s.surrogate + o.value_coef * s.value_loss - o.entropy_coef * s.entropy;
  s.kl = kl * inv_m;
  s.clip_fraction = static_cast<double>(clipped) * inv_m;
  return s;
}

}  // namespace tdes
