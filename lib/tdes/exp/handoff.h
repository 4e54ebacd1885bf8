// Budgets and handoff criteria of the PPO stage (paper Sec. 4.5).
//
// With handoff enabled PPO may use floor(max_fraction x total_env_steps) env steps and hands over
// as soon as any criterion fires: rolling success over the last `window` finished training
// episodes >= success_rate (once the window is full; success_rate 0 = off), mean-action success
// at the latest periodic evaluation >= eval_success_rate (0 = off), no new best rolling return for
// plateau_iterations iterations (0 = off), no periodic evaluation in the last plateau_env_steps env
// steps beat the best evaluation so far by more than plateau_margin_se binomial standard errors,
// once the best reached plateau_min_success (plateau_env_steps 0 = off), or the next iteration
// would exceed the PPO share.
// With handoff disabled PPO runs until the next iteration would exceed the whole budget (the
// PPO-only arm). Criteria are checked between iterations.
#pragma once

#include <cstdint>
#include <deque>
#include <limits>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "tdes/core/config.h"
#include "tdes/rl/ppo.h"

namespace tdes {

enum class StopReason {
  kNone,
  kSuccessRate,
  kEvalSuccess,
  kPlateau,
  kEvalPlateau,
  kMaxFraction,
  kBudget
};

// "success_rate", "eval_success", "plateau", "eval_plateau", "max_fraction", "budget" (or "none")
std::string StopReasonName(StopReason r);
inline bool IsHandoff(StopReason r) {
  return r == StopReason::kSuccessRate || r == StopReason::kEvalSuccess ||
         r == StopReason::kPlateau || r == StopReason::kEvalPlateau ||
         r == StopReason::kMaxFraction;
}

class HandoffTracker {
 public:
  explicit HandoffTracker(const BudgetConfig& budget) : budget_(budget) {}

  // env steps PPO may spend in total
  std::int64_t ppo_budget() const;
  // feeds one iteration's finished episodes
  void Observe(std::span<const EpisodeStat> episodes);
  // feeds the success rate of a periodic mean-action evaluation of `episodes` episodes, taken
  // after env_steps PPO env steps
  void ObserveEval(double success_rate, std::int64_t env_steps, int episodes);
  // the criterion that stops PPO before an iteration of next_batch steps (kNone: go on)
  StopReason Check(std::int64_t env_steps, std::int64_t next_batch) const;

  // NaN until the window has one episode
  double rolling_success() const;
  double rolling_return() const;
  // the latest periodic evaluation's success rate; NaN before the first
  double eval_success() const { return eval_success_; }
  int window_fill() const { return static_cast<int>(success_.size()); }
  int stale_iterations() const { return stale_; }
  // the best periodic evaluation's success rate (NaN before the first) and the env steps of the
  // last evaluation that beat the best before it by the plateau margin
  double eval_best() const { return eval_best_; }
  std::int64_t eval_best_env_steps() const { return eval_best_steps_; }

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
  double eval_best_ = std::numeric_limits<double>::quiet_NaN();
  std::int64_t eval_best_steps_ = 0;
};

}  // namespace tdes
