// tdes-refine: ES refinement of a checkpoint (see tdes/es/refine_run.h); also the noise sampler
// (--sample-noise) and the estimator-variance diagnostic (--diagnose-variance).
// Built with TDES_WITH_MPI, `mpirun -np P tdes-refine ...` splits the population over ranks.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "tdes/core/app.h"
#include "tdes/core/checkpoint.h"
#include "tdes/core/config.h"
#include "tdes/core/error.h"
#include "tdes/core/resources.h"
#include "tdes/es/mpi_communicator.h"
#include "tdes/es/refine_run.h"

#ifdef TDES_WITH_MPI
#include <mpi.h>
#endif

namespace {

#ifdef TDES_WITH_MPI
struct MpiSession {
  MpiSession(int& argc, char**& argv) { MPI_Init(&argc, &argv); }
  ~MpiSession() { MPI_Finalize(); }
};
#endif

}  // namespace

int main(int argc, char** argv) {
#ifdef TDES_WITH_MPI
  MpiSession mpi(argc, argv);
  tdes::MpiCommunicator world;
  tdes::Communicator* comm = &world;
#else
  tdes::Communicator* comm = nullptr;
#endif
  CLI::App app{"tdes-refine: ES refinement (TD-ES and ablations) of a checkpoint", "tdes-refine"};
  std::string config_file, from, method, out, json_out, log_level = "info";
  std::vector<std::string> sets;
  std::uint64_t seed = 0;
  int threads = 0, diagnose = 0;
  std::int64_t sample_noise = 0;
  bool resume = false, force = false;
  app.add_option("--config", config_file,
                 "YAML config (with --resume: defaults to DIR/config.yaml)");
  app.add_option("--from", from, "parent checkpoint (PPO or refined)");
  app.add_option("--method", method,
                 "es.method: tdes, gaussian, gaussian_matched, uniform, "
                 "truncated_gaussian, beta, raised_cosine");
  app.add_option("--set", sets, "override a config key: key.path=value (repeatable)");
  auto* seed_opt = app.add_option("--seed", seed, "run seed (overrides seed)");
  auto* threads_opt = app.add_option("--threads", threads, "OpenMP threads, 0 = all cores");
  app.add_option("--out", out, "run folder (default runs/<task>-<method>-seed<seed>)");
  app.add_flag("--resume", resume, "continue the run in --out from checkpoints/latest.ckpt");
  app.add_flag("--force", force, "replace an existing run folder of the same kind (docs/cli.md)");
  auto* noise_opt = app.add_option("--sample-noise", sample_noise,
                                   "print N draws of sigma x u of the configured law and exit");
  auto* diag_opt =
      app.add_option("--diagnose-variance", diagnose,
                     "K gradient estimates per law at --from; JSON to --json or stdout");
  app.add_option("--json", json_out, "output file of --diagnose-variance");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");

  return tdes::RunApp(app, argc, argv, [&] {
    tdes::SetLogLevel(log_level);
    if (comm != nullptr && comm->rank() != 0) spdlog::set_level(spdlog::level::warn);
    if (!method.empty()) sets.push_back("es.method=" + method);
    if (seed_opt->count() > 0) sets.push_back("seed=" + std::to_string(seed));
    if (threads_opt->count() > 0) {
      tdes::RequireThreads(threads, "--threads");
      sets.push_back("threads=" + std::to_string(threads));
    }

    if (noise_opt->count() > 0) {
      // the law and sigma come from the config (or the defaults): the task does not matter
      const tdes::Config cfg = config_file.empty()
                                   ? tdes::ParseConfig("task: reach\n", "<defaults>", sets)
                                   : tdes::LoadConfig(config_file, sets);
      const std::vector<double> draws = tdes::SampleNoise(cfg, sample_noise);
      if (comm == nullptr || comm->rank() == 0) {
        for (double x : draws) std::printf("%.17g\n", x);
      }
      return 0;
    }

    if (config_file.empty()) {
      if (!(resume && !out.empty())) {
        throw tdes::UsageError("--config F is required (or --resume --out DIR)");
      }
      config_file = (std::filesystem::path(out) / "config.yaml").string();
    }
    const tdes::Config cfg = tdes::LoadConfig(config_file, sets);

    if (diag_opt->count() > 0) {
      if (from.empty()) throw tdes::UsageError("--diagnose-variance needs --from CKPT");
      if (!std::filesystem::exists(from)) {
        throw tdes::UsageError("--from: " + from + " does not exist");
      }
      const tdes::Checkpoint ckpt = tdes::LoadCheckpoint(from, cfg.task);
      const auto j = tdes::DiagnoseVariance(cfg, ckpt, from, diagnose);
      if (json_out.empty()) {
        std::printf("%s\n", j.dump(1).c_str());
      } else {
        tdes::WriteFileAtomic(json_out, j.dump(1) + "\n");
      }
      return 0;
    }

    tdes::RefineOptions options;
    options.config = cfg;
    options.from = from;
    options.out = out.empty() ? std::filesystem::path("runs") / (cfg.task + "-" + cfg.es.method +
                                                                 "-seed" + std::to_string(cfg.seed))
                              : std::filesystem::path(out);
    options.resume = resume;
    options.force = force;
    options.comm = comm;
    options.progress_line = ::isatty(STDOUT_FILENO) != 0;
    options.stop_requested = [] { return tdes::StopSignal(); };

    tdes::InstallStopSignals();
    const tdes::RefineResult r = tdes::RunRefinement(options);
    // 130 for SIGINT, 143 for SIGTERM: the signal the ranks agreed on, so every rank of an MPI
    // job exits the same way wherever the signal arrived (and mpirun reports that code)
    if (r.interrupted) return 128 + r.stop_signal;
    if (comm == nullptr || comm->rank() == 0) {
      std::printf(
          "%s %s: %lld generations, %lld refinement env steps, center return %.4f "
          "success %.3f, checkpoint %s\n",
          cfg.task.c_str(), cfg.es.method.c_str(), static_cast<long long>(r.generations),
          static_cast<long long>(r.es_env_steps), r.center_return, r.center_success,
          r.checkpoint.c_str());
    }
    return 0;
  });
}
