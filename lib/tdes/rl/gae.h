// Generalized advantage estimation with rsl_rl's episode handling, on rollouts stored time-major
// (sample t * num_envs + i is env i at step t).
//
// A time-out (truncated) is not an end of the task: its reward gets + gamma * V(s_final), the
// value of the episode's last observation (VecEnv::final_observations), and the recursion
// stops there because the next sample belongs to a new episode. A true termination stops the
// recursion with no bootstrap. The rollout's last step bootstraps with last_values.
#pragma once

#include <cstdint>
#include <vector>

#include "tdes/core/linalg.h"

namespace tdes {

void ComputeGae(int steps, int num_envs, const Vector& rewards, const Vector& values,
                const std::vector<std::uint8_t>& terminated,
                const std::vector<std::uint8_t>& truncated, const Vector& timeout_values,
                const Vector& last_values, double gamma, double lam, Vector& advantages,
                Vector& returns);

// (a - mean) / (std + 1e-8), std with ddof 1 as torch.std
void NormalizeAdvantages(Vector& advantages);

// 1 - Var(returns - values) / Var(returns); NaN when returns are constant
double ExplainedVariance(const Vector& values, const Vector& returns);

}  // namespace tdes
