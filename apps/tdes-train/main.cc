// tdes-train: PPO pretraining of one task from a YAML config (see tdes/exp/train.h).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tdes/core/app.h"
#include "tdes/core/config.h"
#include "tdes/core/error.h"
#include "tdes/core/resources.h"
#include "tdes/exp/train.h"

int main(int argc, char** argv) {
  CLI::App app{"tdes-train: PPO pretraining with checkpoints, handoff and resume", "tdes-train"};
  std::string config_file, out, log_level = "info";
  std::vector<std::string> sets;
  std::uint64_t seed = 0;
  int threads = 0;
  bool resume = false, force = false;
  app.add_option("--config", config_file,
                 "YAML config (with --resume: defaults to DIR/config.yaml)");
  app.add_option("--set", sets, "override a config key: key.path=value (repeatable)");
  auto* seed_opt = app.add_option("--seed", seed, "run seed (overrides seed)");
  auto* threads_opt =
      app.add_option("--threads", threads, "OpenMP threads, 0 = all cores (overrides threads)");
  app.add_option("--out", out, "run folder (default runs/<task>-seed<seed>)");
  app.add_flag("--resume", resume, "continue the run in --out from checkpoints/latest.ckpt");
  app.add_flag("--force", force, "replace an existing run folder of the same kind (docs/cli.md)");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off");

  return tdes::RunApp(app, argc, argv, [&] {
    tdes::SetLogLevel(log_level);
    if (config_file.empty()) {
      if (!(resume && !out.empty()))
        throw tdes::UsageError("--config F is required (or --resume --out DIR)");
      config_file = (std::filesystem::path(out) / "config.yaml").string();
    }
    if (seed_opt->count() > 0) sets.push_back("seed=" + std::to_string(seed));
    if (threads_opt->count() > 0) {
      tdes::RequireThreads(threads, "--threads");
      sets.push_back("threads=" + std::to_string(threads));
    }
    tdes::TrainOptions options;
    options.config = tdes::LoadConfig(config_file, sets);
    options.out = out.empty()
                      ? std::filesystem::path("runs") /
                            (options.config.task + "-seed" + std::to_string(options.config.seed))
                      : std::filesystem::path(out);
    options.resume = resume;
    options.force = force;
    options.progress_line = ::isatty(STDOUT_FILENO) != 0;
    options.stop_requested = [] { return tdes::StopSignal() != 0; };

    tdes::InstallStopSignals();
    const tdes::TrainResult r = tdes::RunTraining(options);
    if (r.interrupted) return tdes::InterruptedExitCode();
    std::printf("%s: %s after %lld env steps, rolling success %.3f, checkpoint %s\n",
                options.config.task.c_str(), tdes::StopReasonName(r.reason).c_str(),
                static_cast<long long>(r.ppo_env_steps), r.rolling_success, r.checkpoint.c_str());
    return 0;
  });
}
