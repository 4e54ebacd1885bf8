#include "tdes/eval/stats_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

namespace tdes {
namespace {

nlohmann::ordered_json IntervalJson(const Interval& i) { return {i.low, i.high}; }

std::string Pct(double x) {
  if (std::isnan(x)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f%%", 100.0 * x);
  return buf;
}

std::string PctCi(double x, const Interval& ci) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.1f%% (%.1f-%.1f%%)", 100.0 * x, 100.0 * ci.low,
                100.0 * ci.high);
  return buf;
}

}  // namespace

nlohmann::ordered_json ToJson(const StatsReport& r) {
  nlohmann::ordered_json j;
  j["results"] = r.source;
  j["tasks"] = r.tasks;
  j["methods"] = r.methods;
  j["reps"] = r.options.reps;
  j["profile_reps"] = r.options.profile_reps;
  j["seed"] = r.options.seed;
  j["confidence"] = r.options.confidence;
  j["baseline"] = r.options.baseline.empty() ? nlohmann::ordered_json(nullptr)
                                             : nlohmann::ordered_json(r.options.baseline);
  auto& per_task = j["per_task"] = nlohmann::ordered_json::object();
  for (std::size_t t = 0; t < r.tasks.size(); ++t) {
    auto& jt = per_task[r.tasks[t]] = nlohmann::ordered_json::object();
    for (std::size_t m = 0; m < r.methods.size(); ++m) {
      const TaskMethodSummary& s = r.per_task[t][m];
      // NaN (the std of a single run) is written as null
      jt[r.methods[m]] = {{"n", s.n},     {"mean", s.mean}, {"std", s.std}, {"min", s.min},
                          {"max", s.max}, {"p5", s.p5},     {"p95", s.p95}};
    }
  }
  auto& agg = j["aggregate"] = nlohmann::ordered_json::object();
  for (std::size_t m = 0; m < r.methods.size(); ++m) {
    const MethodAggregate& a = r.aggregate[m];
    agg[r.methods[m]] = {{"iqm", a.iqm},
                         {"iqm_ci", IntervalJson(a.iqm_ci)},
                         {"mean", a.mean},
                         {"mean_ci", IntervalJson(a.mean_ci)},
                         {"median", a.median},
                         {"median_ci", IntervalJson(a.median_ci)},
                         {"optimality_gap", a.optimality_gap},
                         {"optimality_gap_ci", IntervalJson(a.optimality_gap_ci)}};
  }
  auto& poi = j["probability_of_improvement"] = nlohmann::ordered_json::array();
  for (const Improvement& i : r.improvements) {
    poi.push_back({{"x", i.x}, {"y", i.y}, {"p", i.p}, {"ci", IntervalJson(i.ci)}});
  }
  auto& prof = j["performance_profile"] = nlohmann::ordered_json::object();
  prof["tau"] = r.tau;
  for (std::size_t m = 0; m < r.methods.size(); ++m) {
    prof[r.methods[m]] = {{"fraction", r.profiles[m].fraction},
                          {"ci_low", r.profiles[m].ci_low},
                          {"ci_high", r.profiles[m].ci_high}};
  }
  return j;
}

std::string ToMarkdown(const StatsReport& r) {
  std::ostringstream md;
  const int conf = static_cast<int>(std::lround(100.0 * r.options.confidence));
  md << "Per-task success rate (mean ± std over runs; n runs per cell in the JSON).\n\n";
  md << "| Task |";
  for (const auto& m : r.methods) md << " " << m << " |";
  md << "\n|---|";
  for (std::size_t m = 0; m < r.methods.size(); ++m) md << "---|";
  md << "\n";
  for (std::size_t t = 0; t < r.tasks.size(); ++t) {
    double best = -1.0;
    for (const auto& s : r.per_task[t]) best = std::max(best, s.mean);
    md << "| " << r.tasks[t] << " |";
    for (const auto& s : r.per_task[t]) {
      std::string cell = Pct(s.mean) + (s.n < 2 ? " (n=1)" : " ± " + Pct(s.std));
      if (s.mean == best && r.methods.size() > 1) cell = "**" + cell + "**";
      md << " " << cell << " |";
    }
    md << "\n";
  }

  const bool with_baseline = !r.options.baseline.empty();
  md << "\nAggregate success rate over all tasks (" << conf << "% stratified bootstrap CIs, "
     << r.options.reps << " reps, seed " << r.options.seed << ").\n\n";
  md << "| Method | IQM (" << conf << "% CI) | Mean (" << conf << "% CI) |";
  if (with_baseline) md << " P(Improvement vs " << r.options.baseline << ") |";
  md << "\n|---|---|---|" << (with_baseline ? "---|" : "") << "\n";
  for (std::size_t m = 0; m < r.methods.size(); ++m) {
    const MethodAggregate& a = r.aggregate[m];
    md << "| " << r.methods[m] << " | " << PctCi(a.iqm, a.iqm_ci) << " | "
       << PctCi(a.mean, a.mean_ci) << " |";
    if (with_baseline) {
      if (r.methods[m] == r.options.baseline) {
        md << " -- |";
      } else {
        for (const Improvement& i : r.improvements) {
          if (i.x == r.methods[m]) md << " " << PctCi(i.p, i.ci) << " |";
        }
      }
    }
    md << "\n";
  }

  md << "\nMedian of task means and optimality gap (threshold 1).\n\n";
  md << "| Method | Median (" << conf << "% CI) | Optimality gap (" << conf << "% CI) |\n";
  md << "|---|---|---|\n";
  for (std::size_t m = 0; m < r.methods.size(); ++m) {
    const MethodAggregate& a = r.aggregate[m];
    md << "| " << r.methods[m] << " | " << PctCi(a.median, a.median_ci) << " | "
       << PctCi(a.optimality_gap, a.optimality_gap_ci) << " |\n";
  }

  if (!r.improvements.empty()) {
    md << "\nProbability of improvement P(X > Y), Mann-Whitney U averaged over tasks.\n\n";
    md << "| X | Y | P(X > Y) (" << conf << "% CI) |\n|---|---|---|\n";
    for (const Improvement& i : r.improvements) {
      md << "| " << i.x << " | " << i.y << " | " << PctCi(i.p, i.ci) << " |\n";
    }
  }
  return md.str();
}

}  // namespace tdes
