// The exploration noise of PPO's sampled actions, a = mean + std * e, optionally correlated in
// time.
//
// Per env and action dimension j, e follows an AR(1) process
//   e_t = rho_j e_{t-1} + sqrt(1 - rho_j^2) xi_t,   xi_t ~ N(0, 1),
// restarted from a fresh N(0, 1) draw at each episode's first step. Its marginal is N(0, 1) at
// every step, so each action still has the policy's density: PPO's log-probs, ratios and entropy
// are unchanged; what changes is that the noise persists for about 1 / (1 - rho) control steps. It
// is meant for a binary gripper whose fingers take several steps to close, while independent noise
// around a mean near 0 flips the command every other step; no config uses it (on Lift-Cube it did
// not find the grasp: docs/experiments/lift-exploration.md). rho_j = 0 is PPO's independent noise,
// the same draws bit for bit.
#pragma once

#include <vector>

#include "tdes/core/linalg.h"
#include "tdes/core/rng.h"

namespace tdes {

class ActionNoise {
 public:
  ActionNoise() = default;
  // correlation: empty (all 0), one value for every dimension, or one per dimension, each in [0, 1]
  ActionNoise(int num_envs, int action_dim, const std::vector<double>& correlation);

  // The next noise of every env, drawn env by env and dimension by dimension from rng (one normal
  // each, as independent noise draws them). episode_step[i] == 0 restarts env i's process.
  const RowMatrix& Next(Rng& rng, const std::vector<int>& episode_step);

  // any rho_j > 0: only then does the last noise carry over and belong in a checkpoint
  bool correlated() const { return correlated_; }
  const RowMatrix& last() const { return noise_; }
  void set_last(const RowMatrix& noise) { noise_ = noise; }

 private:
  Eigen::ArrayXd rho_, innovation_;  // rho_j and sqrt(1 - rho_j^2)
  bool correlated_ = false;
  RowMatrix noise_;  // num_envs x action_dim, the last draw
};

}  // namespace tdes
