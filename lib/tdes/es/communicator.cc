#include "tdes/es/communicator.h"

#include <algorithm>

#include "tdes/core/error.h"

namespace tdes {

void LocalCommunicator::AllGather(std::span<const double> local, std::span<const int> counts,
                                  std::span<double> all) {
  if (counts.size() != 1 || static_cast<std::size_t>(counts[0]) != local.size() ||
      all.size() != local.size()) {
    throw UsageError("LocalCommunicator::AllGather: inconsistent counts");
  }
  std::copy(local.begin(), local.end(), all.begin());
}

Share ShareOf(int n, int rank, int size) {
  const auto lo = static_cast<std::int64_t>(n) * rank / size;
  const auto hi = static_cast<std::int64_t>(n) * (rank + 1) / size;
  return {static_cast<int>(lo), static_cast<int>(hi)};
}

}  // namespace tdes
