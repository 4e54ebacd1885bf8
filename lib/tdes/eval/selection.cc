#include "tdes/eval/selection.h"

namespace tdes {

bool ValidationBest::Offer(double success, double ret, std::int64_t at) {
  // a non-finite evaluation never wins; ties keep the earlier one
  if (!std::isfinite(success)) return false;
  const double r = std::isfinite(ret) ? ret : -std::numeric_limits<double>::infinity();
  const bool better = empty() || success > success_ || (success == success_ && r > ret_);
  if (!better) return false;
  success_ = success;
  ret_ = r;
  at_ = at;
  return true;
}

nlohmann::json ValidationBest::ToJson() const {
  if (empty()) return nullptr;
  return {{"success", success_},
          {"return", std::isfinite(ret_) ? nlohmann::json(ret_) : nlohmann::json(nullptr)},
          {"at", at_}};
}

ValidationBest ValidationBest::FromJson(const nlohmann::json& j) {
  ValidationBest b;
  if (j.is_null()) return b;
  b.success_ = j.at("success").get<double>();
  b.ret_ = j.at("return").is_null() ? -std::numeric_limits<double>::infinity()
                                    : j.at("return").get<double>();
  b.at_ = j.at("at").get<std::int64_t>();
  return b;
}

}  // namespace tdes
