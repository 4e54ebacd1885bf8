// The results table (results.csv) that tdes-eval stats reads.
//
// Header `task,method,seed,success_rate` in any column order, further columns allowed and ignored.
// Every malformed input is a UsageError with one line "<file>:<line>: <problem>": a missing column,
// a row with the wrong number of fields, an empty name, a seed that is not an integer, a success
// rate that is not a finite number in [0, 1], a duplicate (task, method, seed), or a method that
// has rows for some task but not for another. Fields may be double-quoted ("a,b", "" for a quote).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tdes {

struct ResultsTable {
  std::string source;                // the file name used in messages
  std::vector<std::string> tasks;    // in order of first appearance
  std::vector<std::string> methods;  // in order of first appearance
  // scores[t][m] and seeds[t][m]: the runs of methods[m] on tasks[t], in file order
  std::vector<std::vector<std::vector<double>>> scores;
  std::vector<std::vector<std::vector<std::int64_t>>> seeds;
  int rows = 0;
};

// Parses CSV text; source names the input in error messages.
ResultsTable ParseResultsCsv(std::string_view text, const std::string& source);

// Reads and parses a results file; an unreadable file is a UsageError too.
ResultsTable ReadResultsCsv(const std::string& path);

}  // namespace tdes
