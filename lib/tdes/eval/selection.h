// Policy selection on validation episodes (ppo.select, es.select = best_validation).
//
// A run evaluates its policy periodically with mean actions on the validation stream (never the
// test episodes of `tdes-eval policy`); the selected policy is the evaluation with the highest
// success rate, ties broken by the higher mean return, then by the earlier evaluation. The
// record is carried in checkpoints so a resumed run selects exactly as an uninterrupted one.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

namespace tdes {

class ValidationBest {
 public:
  // Offers the evaluation at `at` (an iteration or generation); true when it becomes the best.
  bool Offer(double success, double ret, std::int64_t at);

  bool empty() const { return at_ < 0; }
  double success() const { return success_; }
  double ret() const { return ret_; }
  std::int64_t at() const { return at_; }

  nlohmann::json ToJson() const;
  // the empty record for null (a checkpoint written without selection)
  static ValidationBest FromJson(const nlohmann::json& j);

 private:
  double success_ = std::numeric_limits<double>::quiet_NaN();
  double ret_ = std::numeric_limits<double>::quiet_NaN();
  std::int64_t at_ = -1;
};

// The binomial standard error of a success rate p measured on n episodes.
inline double BinomialStandardError(double p, int n) {
  return n > 0 ? std::sqrt(std::max(0.0, p * (1.0 - p)) / n) : 0.0;
}

}  // namespace tdes
