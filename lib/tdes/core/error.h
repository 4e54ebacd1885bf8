// Error types that the apps map onto exit codes (README.md, Exit codes).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace tdes {

// Bad usage, config or input: the apps print the message on one line and exit with 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure while running (simulation, I/O): the apps exit with 1.
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "a, b, c": the valid names a message lists
inline std::string JoinedNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace tdes
