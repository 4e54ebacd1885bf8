#include "tdes/es/mpi_communicator.h"

#ifdef TDES_WITH_MPI

#include <mpi.h>

#include <vector>

#include "tdes/core/error.h"

namespace tdes {

MpiCommunicator::MpiCommunicator() {
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

void MpiCommunicator::AllGather(std::span<const double> local, std::span<const int> counts,
                                std::span<double> all) {
  if (static_cast<int>(counts.size()) != size_) {
    throw RuntimeError("MpiCommunicator::AllGather: one count per rank expected");
  }
  std::vector<int> displs(size_, 0);
  for (int r = 1; r < size_; ++r) displs[r] = displs[r - 1] + counts[r - 1];
  MPI_Allgatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, all.data(),
                 counts.data(), displs.data(), MPI_DOUBLE, MPI_COMM_WORLD);
}

std::int64_t MpiCommunicator::AllSum(std::int64_t value) {
  long long in = value, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD);
  return out;
}

std::uint64_t MpiCommunicator::Broadcast(std::uint64_t value) {
  unsigned long long v = value;
  MPI_Bcast(&v, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  return v;
}

void MpiCommunicator::Barrier() { MPI_Barrier(MPI_COMM_WORLD); }

}  // namespace tdes

#endif  // TDES_WITH_MPI
