// Running observation normalizer (rsl_rl's EmpiricalNormalization plus clipping and a freeze).
//
// Update merges a batch's mean and (biased) variance into the running statistics with Chan's
// parallel formula; Normalize maps x to clip((x - mean) / (sqrt(var) + eps), +-clip). Disabled,
// it is the identity. It is part of the policy and travels in every checkpoint.
#pragma once

#include "tdes/core/linalg.h"

namespace tdes {

class ObsNormalizer {
 public:
  static constexpr double kEps = 1e-2;  // rsl_rl's epsilon, added to the std

  ObsNormalizer() = default;
  ObsNormalizer(int dim, bool enabled, double clip);

  void Update(const RowMatrix& batch);
  void Normalize(const RowMatrix& in, RowMatrix& out) const;

  int dim() const { return static_cast<int>(mean_.size()); }
  bool enabled() const { return enabled_; }
  bool frozen() const { return frozen_; }
  void set_frozen(bool frozen) { frozen_ = frozen; }
  double clip() const { return clip_; }
  double count() const { return count_; }
  const Vector& mean() const { return mean_; }
  const Vector& var() const { return var_; }
  // restores saved statistics (checkpoints)
  void SetState(const Vector& mean, const Vector& var, double count, bool frozen);

 private:
  void RefreshScale();

  bool enabled_ = false;
  bool frozen_ = false;
  double clip_ = 10.0;
  double count_ = 0.0;
  Vector mean_, var_, inv_scale_;
};

}  // namespace tdes
