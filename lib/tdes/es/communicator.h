// The few collectives the ES refiner needs, so the refiner runs unchanged on one process or
// across MPI ranks (mpi_communicator.h). Only fitness scalars and step counts cross ranks:
// every rank regenerates every perturbation from the shared seed (noise.h) and applies the
// identical update.
#pragma once

#include <cstdint>
#include <span>

namespace tdes {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  // Concatenates each rank's local values in rank order into all (size = sum of counts).
  virtual void AllGather(std::span<const double> local, std::span<const int> counts,
                         std::span<double> all) = 0;
  // Integer sum over ranks (exact, so order does not matter).
  virtual std::int64_t AllSum(std::int64_t value) = 0;
  // Rank 0's value on every rank.
  virtual std::uint64_t Broadcast(std::uint64_t value) = 0;
  virtual void Barrier() = 0;
};

// One process.
class LocalCommunicator final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void AllGather(std::span<const double> local, std::span<const int> counts,
                 std::span<double> all) override;
  std::int64_t AllSum(std::int64_t value) override { return value; }
  std::uint64_t Broadcast(std::uint64_t value) override { return value; }
  void Barrier() override {}
};

// Rank r's contiguous share [begin, end) of n items split over size ranks.
struct Share {
  int begin = 0, end = 0;
};
Share ShareOf(int n, int rank, int size);

}  // namespace tdes
