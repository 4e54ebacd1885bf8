#include "tdes/core/resources.h"

#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "tdes/core/error.h"

namespace tdes {
namespace {

int Cores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof(set), &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace

int MaxThreads() { return std::max(64, 4 * Cores()); }

void RequireThreads(std::int64_t threads, const std::string& what) {
  const int cap = MaxThreads();
  if (threads < 0 || threads > cap) {
    throw UsageError(what + " = " + std::to_string(threads) + ": expected 0 (all cores) to " +
                     std::to_string(cap) + " (4 per core of the " + std::to_string(Cores()) +
                     " this process may use, at least 64)");
  }
}

double MemoryBudgetBytes() {
  const double physical =
      static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
  double budget = physical / 2;
  rlimit as{};
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY) {
    budget = std::min(budget, static_cast<double>(as.rlim_cur) / 2);
  }
  return budget;
}

void RequireMemory(double bytes, const std::string& what) {
  const double budget = MemoryBudgetBytes();
  if (bytes > budget) {
    throw UsageError(what + " needs about " + FormatBytes(bytes) + ", more than the " +
                     FormatBytes(budget) +
                     " a request may take (half of the memory this process may use)");
  }
}

std::string FormatBytes(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB", "EB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 6) {
    bytes /= 1000.0;
    ++u;
  }
  char buf[32];
  std::snprintf(buf, sizeof(buf), bytes < 10.0 && u > 0 ? "%.1f %s" : "%.0f %s", bytes, units[u]);
  return buf;
}

}  // namespace tdes
