#include "tdes/nn/gaussian.h"

#include <cmath>
#include <numbers>

namespace tdes {

void GaussianLogProb(const RowMatrix& mean, const Vector& log_std, const RowMatrix& actions,
                     Vector& out) {
  const Eigen::Index n = mean.rows(), k = mean.cols();
  const Eigen::ArrayXd inv_var = (-2.0 * log_std.array()).exp();
  const double norm =
      -log_std.sum() - 0.5 * static_cast<double>(k) * std::log(2.0 * std::numbers::pi);
  out.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double q = 0.0;
    for (Eigen::Index j = 0; j < k; ++j) {
      const double d = actions(i, j) - mean(i, j);
      q += d * d * inv_var[j];
    }
    out[i] = norm - 0.5 * q;
  }
}

double GaussianEntropy(const Vector& log_std) {
  return log_std.sum() +
         0.5 * static_cast<double>(log_std.size()) * (1.0 + std::log(2.0 * std::numbers::pi));
}

void GaussianKl(const RowMatrix& mean0, const Vector& log_std0, const RowMatrix& mean1,
                const Vector& log_std1, Vector& out) {
  const Eigen::Index n = mean0.rows(), k = mean0.cols();
  const Eigen::ArrayXd var0 = (2.0 * log_std0.array()).exp();
  const Eigen::ArrayXd inv2var1 = 0.5 * (-2.0 * log_std1.array()).exp();
  const double log_ratio = (log_std1 - log_std0).sum();
  out.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = log_ratio - 0.5 * static_cast<double>(k);
    for (Eigen::Index j = 0; j < k; ++j) {
      const double d = mean0(i, j) - mean1(i, j);
      s += (var0[j] + d * d) * inv2var1[j];
    }
    out[i] = s;
  }
}

}  // namespace tdes
