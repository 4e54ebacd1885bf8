// Machine limits that requests for threads and memory are checked against before anything is
// allocated: a request past them is bad input (UsageError, exit 2) that names the limit and the
// figure, never an hour of swapping, a bad_alloc or ten thousand threads.
#pragma once

#include <cstdint>
#include <string>

namespace tdes {

// The most OpenMP threads any tool starts: 4 per core this process may run on, at least 64.
int MaxThreads();

// UsageError unless 0 <= threads <= MaxThreads() (0 = all cores). what names the setting
// ("threads", "--threads").
void RequireThreads(std::int64_t threads, const std::string& what);

// The memory a request may plan for: half of physical memory, or less under an address-space
// limit (ulimit -v).
double MemoryBudgetBytes();

// UsageError when bytes exceeds MemoryBudgetBytes(): "<what> needs about 3.4 TB, more than the
// 62 GB (half of this machine's memory) a request may take".
void RequireMemory(double bytes, const std::string& what);

// "3.4 GB", "512 MB", "12 kB", "17 B"
std::string FormatBytes(double bytes);

}  // namespace tdes
