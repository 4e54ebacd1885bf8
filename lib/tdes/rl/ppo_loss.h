// The PPO loss of rsl_rl and its exact gradient with respect to every trainable parameter.
//
//   loss = mean_i max(-A_i r_i, -A_i clip(r_i, 1 - c, 1 + c))                  surrogate
//        + value_coef * mean_i max((V_i - R_i)^2, (V_old_i + clip(V_i - V_old_i, +-c) - R_i)^2)
//        - entropy_coef * H(log_std)
// with r_i = exp(log pi(a_i | s_i) - log pi_old(a_i | s_i)); without value_clip the value term
// is mean_i (V_i - R_i)^2. The KL reported is the analytic KL(pi_old || pi) per sample, meaned.
#pragma once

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

struct PpoLossBuffers {
  MlpBuffers actor, critic;
  RowMatrix d_mean, d_value;
  Vector log_prob, kl;
};

// Sets grad (resized to num_trainable) to dLoss/dparams, laid out as ActorCritic's flat vector.
PpoLossStats PpoLossAndGradient(const ActorCritic& net, const PpoBatch& batch,
                                const PpoLossOptions& options, Vector& grad,
                                PpoLossBuffers& ws);

}  // namespace tdes
