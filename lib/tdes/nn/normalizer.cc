#include "tdes/nn/normalizer.h"

#include "tdes/core/error.h"

namespace tdes {

ObsNormalizer::ObsNormalizer(int dim, bool enabled, double clip)
    : enabled_(enabled), clip_(clip), mean_(Vector::Zero(dim)), var_(Vector::Ones(dim)) {
  RefreshScale();
}

void ObsNormalizer::Update(const RowMatrix& batch) {
  if (!enabled_ || frozen_ || batch.rows() == 0) return;
  const double n = static_cast<double>(batch.rows());
  const Eigen::RowVectorXd batch_mean = batch.colwise().mean();
  const Eigen::RowVectorXd batch_var =
      (batch.rowwise() - batch_mean).array().square().colwise().sum() / n;
  count_ += n;
  const double rate = n / count_;
  const Vector delta = batch_mean.transpose() - mean_;
  mean_ += rate * delta;
  var_ += rate * (batch_var.transpose() - var_ +
                  (delta.array() * (batch_mean.transpose() - mean_).array()).matrix());
  RefreshScale();
}

void ObsNormalizer::Normalize(const RowMatrix& in, RowMatrix& out) const {
  if (!enabled_) {
    out = in;
    return;
  }
  if (in.cols() != dim()) throw UsageError("normalizer input has the wrong width");
  out.resize(in.rows(), in.cols());
  for (Eigen::Index i = 0; i < in.rows(); ++i) {
    for (Eigen::Index j = 0; j < in.cols(); ++j) {
      const double x = (in(i, j) - mean_[j]) * inv_scale_[j];
      out(i, j) = x > clip_ ? clip_ : (x < -clip_ ? -clip_ : x);
    }
  }
}

void ObsNormalizer::SetState(const Vector& mean, const Vector& var, double count, bool frozen) {
  if (mean.size() != mean_.size() || var.size() != var_.size()) {
    throw UsageError("normalizer statistics have the wrong size");
  }
  mean_ = mean;
  var_ = var;
  count_ = count;
  frozen_ = frozen;
  RefreshScale();
}

void ObsNormalizer::RefreshScale() { inv_scale_ = (var_.array().sqrt() + kEps).inverse().matrix(); }

}  // namespace tdes
