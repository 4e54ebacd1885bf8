#include "tdes/eval/results_csv.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "tdes/core/error.h"
#include "tdes/core/files.h"

namespace tdes {
namespace {

constexpr std::array<const char*, 4> kRequired = {"task", "method", "seed", "success_rate"};

[[noreturn]] void Fail(const std::string& source, int line, const std::string& what) {
  throw UsageError(source + ":" + std::to_string(line) + ": " + what);
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

// splits one CSV line; quoted fields may hold commas and doubled quotes
std::vector<std::string> SplitLine(std::string_view line, const std::string& source, int lineno) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  while (true) {
    std::string field;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i < line.size() && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          closed = true;
          break;
        }
        field += line[i++];
      }
      if (!closed) Fail(source, lineno, "unterminated quoted field");
      const std::size_t comma = line.find(',', i);
      if (!Trim(line.substr(i, comma == std::string_view::npos ? line.npos : comma - i)).empty()) {
        Fail(source, lineno, "text after a closing quote");
      }
      i = comma;
    } else {
      const std::size_t comma = line.find(',', i);
      field = std::string(
          Trim(line.substr(i, comma == std::string_view::npos ? line.npos : comma - i)));
      i = comma;
    }
    fields.push_back(std::move(field));
    if (i == std::string_view::npos) break;
    ++i;
  }
  return fields;
}

std::size_t IndexOf(std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) return static_cast<std::size_t>(it - names.begin());
  names.push_back(name);
  return names.size() - 1;
}

using Lines = std::vector<std::pair<int, std::string_view>>;  // 1-based number, text

// the non-empty physical lines, with their line numbers
Lines NonEmptyLines(std::string_view text) {
  Lines lines;
  int lineno = 0;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++lineno;
    const std::string_view line = Trim(text.substr(start, end - start));
    if (!line.empty()) lines.emplace_back(lineno, line);
    start = end + 1;
  }
  return lines;
}

// the header's columns of the four required fields
std::array<std::size_t, 4> RequiredColumns(const std::vector<std::string>& header,
                                           const std::string& source, int header_line) {
  std::array<std::size_t, 4> col{};
  for (std::size_t k = 0; k < kRequired.size(); ++k) {
    const auto hits = std::count(header.begin(), header.end(), kRequired[k]);
    if (hits == 0) {
      Fail(source, header_line,
           std::string("missing column '") + kRequired[k] +
               "' (the header needs task,method,seed,success_rate)");
    }
    if (hits > 1) Fail(source, header_line, std::string("column '") + kRequired[k] + "' twice");
    col[k] = static_cast<std::size_t>(std::find(header.begin(), header.end(), kRequired[k]) -
                                      header.begin());
  }
  return col;
}

std::int64_t ParseSeed(const std::string& text, const std::string& source, int ln) {
  std::int64_t seed = 0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), seed);
  if (text.empty() || ec != std::errc() || p != text.data() + text.size()) {
    Fail(source, ln, "seed '" + text + "' is not an integer");
  }
  return seed;
}

double ParseScore(const std::string& text, const std::string& source, int ln) {
  double score = 0.0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), score);
  if (text.empty() || ec != std::errc() || p != text.data() + text.size() ||
      !std::isfinite(score)) {
    Fail(source, ln, "success_rate '" + text + "' is not a number");
  }
  if (score < 0.0 || score > 1.0) Fail(source, ln, "success_rate " + text + " is outside [0, 1]");
  return score;
}

struct Row {
  std::size_t task, method;
  std::int64_t seed;
  double score;
};

// every method must have runs on every task, or the aggregates compare different task sets
void RequireEveryMethodOnEveryTask(const ResultsTable& table,
                                   const std::vector<int>& task_first_line) {
  for (std::size_t t = 0; t < table.tasks.size(); ++t) {
    for (std::size_t m = 0; m < table.methods.size(); ++m) {
      if (table.scores[t][m].empty()) {
        Fail(table.source, task_first_line[t],
             "task '" + table.tasks[t] + "' (first row here) has no rows for method '" +
                 table.methods[m] + "', which other tasks have");
      }
    }
  }
}

}  // namespace

ResultsTable ParseResultsCsv(std::string_view text, const std::string& source) {
  ResultsTable table;
  table.source = source;
  // a UTF-8 byte-order mark (what spreadsheet programs write) is not part of the first column
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  const Lines lines = NonEmptyLines(text);
  if (lines.empty()) {
    throw UsageError(source + ": empty file (expected a header task,method,seed,success_rate)");
  }
  const int header_line = lines.front().first;
  const std::vector<std::string> header = SplitLine(lines.front().second, source, header_line);
  const std::array<std::size_t, 4> col = RequiredColumns(header, source, header_line);

  std::vector<Row> rows;
  std::map<std::tuple<std::string, std::string, std::int64_t>, int> first_line;
  std::vector<int> task_first_line;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto [ln, line] = lines[r];
    const std::vector<std::string> f = SplitLine(line, source, ln);
    if (f.size() != header.size()) {
      Fail(source, ln,
           std::to_string(f.size()) + " fields, expected " + std::to_string(header.size()) +
               " as in the header");
    }
    const std::string& task = f[col[0]];
    const std::string& method = f[col[1]];
    if (task.empty()) Fail(source, ln, "empty task name");
    if (method.empty()) Fail(source, ln, "empty method name");
    const std::int64_t seed = ParseSeed(f[col[2]], source, ln);
    const double score = ParseScore(f[col[3]], source, ln);
    const auto [it, inserted] = first_line.emplace(std::make_tuple(task, method, seed), ln);
    if (!inserted) {
      Fail(source, ln,
           "duplicate row for task '" + task + "', method '" + method + "', seed " +
               std::to_string(seed) + " (first at line " + std::to_string(it->second) + ")");
    }
    const std::size_t t = IndexOf(table.tasks, task);
    if (t == task_first_line.size()) task_first_line.push_back(ln);
    rows.push_back({t, IndexOf(table.methods, method), seed, score});
  }
  if (rows.empty()) Fail(source, header_line, "no result rows after the header");

  const std::size_t nt = table.tasks.size(), nm = table.methods.size();
  table.scores.assign(nt, std::vector<std::vector<double>>(nm));
  table.seeds.assign(nt, std::vector<std::vector<std::int64_t>>(nm));
  for (const Row& row : rows) {
    table.scores[row.task][row.method].push_back(row.score);
    table.seeds[row.task][row.method].push_back(row.seed);
  }
  table.rows = static_cast<int>(rows.size());
  RequireEveryMethodOnEveryTask(table, task_first_line);
  return table;
}

ResultsTable ReadResultsCsv(const std::string& path) {
  RequireRegularFile(path, "results");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw UsageError("cannot read results file '" + path + "': " + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw UsageError("cannot read results file '" + path + "'");
  return ParseResultsCsv(text.str(), path);
}

}  // namespace tdes
