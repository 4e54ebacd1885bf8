// Diagonal Gaussian with a state-independent log-std: log-prob, entropy and the analytic KL.
#pragma once

#include "tdes/core/linalg.h"

namespace tdes {

// out[i] = log N(actions_i; mean_i, diag(exp(2 log_std)))
void GaussianLogProb(const RowMatrix& mean, const Vector& log_std, const RowMatrix& actions,
                     Vector& out);
// entropy of one sample's distribution (the same for every state)
double GaussianEntropy(const Vector& log_std);
// out[i] = KL(N(mean0_i, std0) || N(mean1_i, std1)), summed over action dims
void GaussianKl(const RowMatrix& mean0, const Vector& log_std0, const RowMatrix& mean1,
                const Vector& log_std1, Vector& out);

}  // namespace tdes
