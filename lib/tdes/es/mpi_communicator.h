// MPI collectives for the ES refiner (OpenMPI). Compiled only with TDES_WITH_MPI, so the
// default build needs no MPI; see docs/es.md for the CMake lines and how to run on a cluster.
#pragma once

#ifdef TDES_WITH_MPI

#include "tdes/es/communicator.h"

namespace tdes {

// Uses MPI_COMM_WORLD; MPI must be initialized before and finalized after its lifetime.
class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator();
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void AllGather(std::span<const double> local, std::span<const int> counts,
                 std::span<double> all) override;
  std::int64_t AllSum(std::int64_t value) override;
  std::uint64_t Broadcast(std::uint64_t value) override;
  void Barrier() override;

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace tdes

#endif  // TDES_WITH_MPI
