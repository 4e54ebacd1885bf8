// Budgets and handoff criteria of the PPO stage (paper Sec. 4.5).
//
// With handoff enabled PPO may use floor(max_fraction x total_env_steps) env steps and hands over
// as soon as any criterion fires: rolling success over the last `window` finished training
// episodes >= success_rate (once the window is full; success_rate 0 = off), mean-action success
// at the latest periodic evaluation >= eval_success_rate (0 = off), no new best rolling return for
// plateau_iterations iterations (0 = off), or the next iteration would exceed the PPO share.
// With handoff disabled PPO runs until the next iteration would exceed the whole budget (the
// PPO-only arm). Criteria are checked between iterations.
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "tdes/core/config.h"
#include "tdes/rl/ppo.h"

namespace tdes {

enum class StopReason { kNone, kSuccessRate, kEvalSuccess, kPlateau, kMaxFraction, kBudget };

// "success_rate", "eval_success", "plateau", "max_fraction", "budget" (or "none")
std::string StopReasonName(StopReason r);
inline bool IsHandoff(StopReason r) {
  return r == StopReason::kSuccessRate || r == StopReason::kEvalSuccess || r == StopReason::kPlateau ||
         r == StopReason::kMaxFraction;
}

class HandoffTracker {
 public:
  explicit HandoffTracker(const BudgetConfig& budget) : budget_(budget) {}

  // env steps PPO may spend in total
  std::int64_t ppo_budget() const;
  // feeds one iteration's finished episodes
  void Observe(std::span<const EpisodeStat> episodes);
  // feeds the success rate of a periodic mean-action evaluation
  void ObserveEval(double success_rate) { eval_success_ = success_rate; }
  // the criterion that stops PPO before an iteration of next_batch steps (kNone: go on)
  StopReason Check(std::int64_t env_steps, std::int64_t next_batch) const;

  // NaN until the window has one episode
  double rolling_success() const;
  double rolling_return() const;
  // the latest periodic evaluation's success rate; NaN before the first
  double eval_success() const { return eval_success_; }
  int window_fill() const { return static_cast<int>(success_.size()); }
  int stale_iterations() const { return stale_; }

  void set_budget(const BudgetConfig& budget) { budget_ = budget; }
  nlohmann::json ToJson() const;
  void FromJson(const nlohmann::json& j);

 private:
  BudgetConfig budget_;
  std::deque<std::uint8_t> success_;
  std::deque<double> return_;
  double best_return_ = 0.0;
  bool has_best_ = false;
  int stale_ = 0;
  double eval_success_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace tdes
