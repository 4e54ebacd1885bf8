#include "tdes/es/mpi_communicator.h"

#ifdef TDES_WITH_MPI

#include <mpi.h>

#include <chrono>
#include <thread>
#include <vector>

#include "tdes/core/error.h"

namespace tdes {
namespace {

// Waits for a nonblocking collective by polling with short sleeps. A blocking MPI collective
// busy-waits: a rank that finished its share early (or waits while rank 0 evaluates the
// center) burns a core, which on a shared or oversubscribed node is taken from the ranks still
// working. 100 us per poll adds well under a millisecond to a generation of seconds.
void Wait(MPI_Request& request) {
  int done = 0;
  MPI_Test(&request, &done, MPI_STATUS_IGNORE);
  while (!done) {
    std::this_thread::sleep_for(std::chrono::microseconds(100));
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
  }
}

}  // namespace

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
  MPI_Request request;
  MPI_Iallgatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, all.data(),
                  counts.data(), displs.data(), MPI_DOUBLE, MPI_COMM_WORLD, &request);
  Wait(request);
}

std::int64_t MpiCommunicator::AllSum(std::int64_t value) {
  long long in = value, out = 0;
  MPI_Request request;
  MPI_Iallreduce(&in, &out, 1, MPI_LONG_LONG, MPI_SUM, MPI_COMM_WORLD, &request);
  Wait(request);
  return out;
}

std::uint64_t MpiCommunicator::Broadcast(std::uint64_t value) {
  unsigned long long v = value;
  MPI_Request request;
  MPI_Ibcast(&v, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD, &request);
  Wait(request);
  return v;
}

void MpiCommunicator::Barrier() {
  MPI_Request request;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);
  Wait(request);
}

}  // namespace tdes

#endif  // TDES_WITH_MPI
