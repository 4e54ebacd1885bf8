// MPI equality driver (built and run by tests/cli/refine_mpi_test.sh with TDES_WITH_MPI):
// refines a Rosenbrock-plus-quadratic objective for a few generations with the population split
// over the ranks and prints, on rank 0, the final parameters as hex floats. The script checks
// that 1 and 2 ranks (and 1 and 2 threads) print identical bytes.
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include "es/analytic_fitness.h"
#include "tdes/es/mpi_communicator.h"
#include "tdes/es/refiner.h"

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  const int threads = argc > 1 ? std::atoi(argv[1]) : 1;
  {
    tdes::MpiCommunicator comm;
    tdes::testing::AnalyticFitness fitness([](std::span<const double> x) {
      return tdes::testing::NegRosenbrock(x.subspan(0, 6)) + tdes::testing::Quadratic(x);
    });
    tdes::RefinerOptions o;
    o.seed = 17;
    o.pairs = 7;  // uneven split over 2 ranks
    o.sigma = 0.05;
    o.sigma_decay = 0.95;
    o.sigma_min = 0.01;
    o.optimizer.kind = tdes::EsOptimizerKind::kAdam;
    o.optimizer.learning_rate = 0.01;
    o.threads = threads;
    std::vector<double> theta(9000, 0.25);
    tdes::Refiner refiner(o, theta, fitness, &comm);
    for (int t = 0; t < 6; ++t) refiner.Step();
    if (comm.rank() == 0) {
      std::printf("steps %lld sigma %a\n", static_cast<long long>(refiner.env_steps()),
                  refiner.sigma());
      for (double v : refiner.theta()) std::printf("%a\n", v);
    }
  }
  MPI_Finalize();
  return 0;
}
