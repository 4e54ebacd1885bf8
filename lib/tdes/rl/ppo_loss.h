// The PPO loss of rsl_rl and its exact gradient with respect to every trainable parameter.
//
//   loss = mean_i max(-A_i r_i, -A_i clip(r_i, 1 - c, 1 + c))                  surrogate
//        + value_coef * mean_i max((V_i - R_i)^2, (V_old_i + clip(V_i - V_old_i, +-c) - R_i)^2)
//        - entropy_coef * H(log_std)
// with r_i = exp(log pi(a_i | s_i) - log pi_old(a_i | s_i)); without value_clip the value term
// is mean_i (V_i - R_i)^2. The KL reported is the analytic KL(pi_old || pi) per sample, meaned.
#pragma once

#include <vector>

#include "tdes/core/linalg.h"
#include "tdes/nn/actor_critic.h"

namespace tdes {

// one minibatch; obs are already normalized
struct PpoBatch {
  RowMatrix obs, actions, old_mean;
  Vector old_log_prob, advantages, returns, old_values;
  Vector old_log_std;
};

struct PpoLossOptions {
  int threads = 1;  // OpenMP threads over fixed row chunks (results do not depend on it)
  double clip = 0.2;
  double value_coef = 1.0;
  double entropy_coef = 0.0;
  bool value_clip = true;
};

struct PpoLossStats {
  double loss = 0.0;
  double surrogate = 0.0;
  double value_loss = 0.0;
  double entropy = 0.0;
  double kl = 0.0;
  double clip_fraction = 0.0;
};

// per-chunk state: the minibatch is cut into chunks of kPpoChunkRows rows whose gradients are
// summed in chunk order, so the result is the same for every thread count
inline constexpr int kPpoChunkRows = 256;
struct PpoChunkBuffers {
  MlpBuffers actor, critic;
  RowMatrix obs, mean_view, d_mean, d_value;
  Vector log_prob, kl, grad;
  double surrogate = 0.0, value_loss = 0.0, kl_sum = 0.0;
  long clipped = 0;
};
struct PpoLossBuffers {
  std::vector<PpoChunkBuffers> chunks;
};

// Sets grad (resized to num_trainable) to dLoss/dparams, laid out as ActorCritic's flat vector.
PpoLossStats PpoLossAndGradient(const ActorCritic& net, const PpoBatch& batch,
                                const PpoLossOptions& options, Vector& grad, PpoLossBuffers& ws);

}  // namespace tdes
