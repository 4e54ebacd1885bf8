#include "tdes/exp/handoff.h"

#include <cmath>
#include <limits>

#include "tdes/eval/selection.h"

namespace tdes {

std::string StopReasonName(StopReason r) {
  switch (r) {
    case StopReason::kNone:
      return "none";
    case StopReason::kSuccessRate:
      return "success_rate";
    case StopReason::kEvalSuccess:
      return "eval_success";
    case StopReason::kPlateau:
      return "plateau";
    case StopReason::kEvalPlateau:
      return "eval_plateau";
    case StopReason::kMaxFraction:
      return "max_fraction";
    case StopReason::kBudget:
      return "budget";
  }
  return "none";
}

std::int64_t HandoffTracker::ppo_budget() const {
  if (!budget_.handoff.enabled) return budget_.total_env_steps;
  return static_cast<std::int64_t>(
      std::floor(budget_.handoff.max_fraction * static_cast<double>(budget_.total_env_steps)));
}

void HandoffTracker::Observe(std::span<const EpisodeStat> episodes) {
  const std::size_t window = static_cast<std::size_t>(budget_.handoff.window);
  for (const EpisodeStat& e : episodes) {
    success_.push_back(e.success);
    return_.push_back(e.ret);
    while (success_.size() > window) {
      success_.pop_front();
      return_.pop_front();
    }
  }
  // plateau: iterations since the rolling return (over a full window) last set a new best
  if (success_.size() < window) return;
  const double r = rolling_return();
  if (!has_best_ || r > best_return_) {
    best_return_ = r;
    has_best_ = true;
    stale_ = 0;
  } else {
    ++stale_;
  }
}

void HandoffTracker::ObserveEval(double success_rate, std::int64_t env_steps, int episodes) {
  eval_success_ = success_rate;
  if (!std::isfinite(success_rate)) return;
  // the clock restarts only on a clear gain; a gain within the margin still raises the bar
  const double margin = std::isnan(eval_best_) ? 0.0
                                               : budget_.handoff.plateau_margin_se *
                                                     BinomialStandardError(eval_best_, episodes);
  if (std::isnan(eval_best_) || success_rate > eval_best_ + margin) eval_best_steps_ = env_steps;
  if (std::isnan(eval_best_) || success_rate > eval_best_) eval_best_ = success_rate;
}

double HandoffTracker::rolling_success() const {
  if (success_.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (auto x : success_) s += x;
  return s / static_cast<double>(success_.size());
}

double HandoffTracker::rolling_return() const {
  if (return_.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (double x : return_) s += x;
  return s / static_cast<double>(return_.size());
}

StopReason HandoffTracker::Check(std::int64_t env_steps, std::int64_t next_batch) const {
  const HandoffConfig& h = budget_.handoff;
  if (h.enabled) {
    const bool full = success_.size() >= static_cast<std::size_t>(h.window);
    if (h.success_rate > 0.0 && full && rolling_success() >= h.success_rate) {
      return StopReason::kSuccessRate;
    }
    if (h.eval_success_rate > 0.0 && eval_success_ >= h.eval_success_rate) {  // false while NaN
      return StopReason::kEvalSuccess;
    }
    if (h.plateau_iterations > 0 && has_best_ && stale_ >= h.plateau_iterations) {
      return StopReason::kPlateau;
    }
    if (h.plateau_env_steps > 0 && eval_best_ >= h.plateau_min_success &&  // false while NaN
        env_steps - eval_best_steps_ >= h.plateau_env_steps) {
      return StopReason::kEvalPlateau;
    }
    if (env_steps + next_batch > ppo_budget()) return StopReason::kMaxFraction;
    return StopReason::kNone;
  }
  if (env_steps + next_batch > budget_.total_env_steps) return StopReason::kBudget;
  return StopReason::kNone;
}

nlohmann::json HandoffTracker::ToJson() const {
  return {
      {"success", std::vector<std::uint8_t>(success_.begin(), success_.end())},
      {"return", ToBinary(std::vector<double>(return_.begin(), return_.end()))},
      {"best_return", best_return_},
      {"has_best", has_best_},
      {"stale", stale_},
      {"eval_success",
       std::isnan(eval_success_) ? nlohmann::json(nullptr) : nlohmann::json(eval_success_)},
      {"eval_best", std::isnan(eval_best_) ? nlohmann::json(nullptr) : nlohmann::json(eval_best_)},
      {"eval_best_env_steps", eval_best_steps_}};
}

void HandoffTracker::FromJson(const nlohmann::json& j) {
  const auto s = j.at("success").get<std::vector<std::uint8_t>>();
  const std::vector<double> r =
      FromBinary(j.at("return"), "state.handoff.return", static_cast<long>(s.size()));
  success_.assign(s.begin(), s.end());
  return_.assign(r.begin(), r.end());
  best_return_ = j.at("best_return").get<double>();
  has_best_ = j.at("has_best").get<bool>();
  stale_ = j.at("stale").get<int>();
  // absent in checkpoints written before the evaluation criterion existed
  const auto e = j.find("eval_success");
  eval_success_ =
      e == j.end() || e->is_null() ? std::numeric_limits<double>::quiet_NaN() : e->get<double>();
  const auto b = j.find("eval_best");
  eval_best_ =
      b == j.end() || b->is_null() ? std::numeric_limits<double>::quiet_NaN() : b->get<double>();
  eval_best_steps_ = j.value("eval_best_env_steps", std::int64_t{0});
  const std::size_t window = static_cast<std::size_t>(budget_.handoff.window);
  while (success_.size() > window) {
    success_.pop_front();
    return_.pop_front();
  }
}

}  // namespace tdes
