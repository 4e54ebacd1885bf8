// Error types that the apps map onto exit codes (README.md, Exit codes).
#pragma once

#include <stdexcept>
#include <string>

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

}  // namespace tdes
