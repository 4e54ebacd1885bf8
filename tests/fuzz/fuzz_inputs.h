// What each libFuzzer target does with one input, shared with the unit test that replays the
// inputs kept in tests/data/fuzz/. Every input either works or throws UsageError (the apps'
// exit 2); a crash, a hang, a sanitizer report or any other exception is a defect.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tdes/core/checkpoint.h"
#include "tdes/core/config.h"
#include "tdes/core/error.h"
#include "tdes/env/task_config.h"
#include "tdes/eval/results_csv.h"
#include "tdes/eval/stats.h"

namespace tdes::fuzz {

// YAML text, then optionally a NUL byte and one --set override per line
inline void ConfigInput(std::string_view input) {
  const std::size_t nul = input.find('\0');
  const std::string yaml(input.substr(0, nul));
  std::vector<std::string> sets;
  if (nul != std::string_view::npos) {
    std::stringstream lines{std::string(input.substr(nul + 1))};
    for (std::string line; std::getline(lines, line);) sets.push_back(line);
  }
  try {
    const Config c = ParseConfig(yaml, "fuzz.yaml", sets, CheckTaskConfig);
    // what run folders and checkpoints store reads back as the same config
    if (ConfigToJson(ConfigFromJson(ConfigToJson(c), "fuzz.json", CheckTaskConfig)) !=
        ConfigToJson(c)) {
      throw std::logic_error("the resolved config does not round-trip");
    }
  } catch (const UsageError&) {
  }
}

// the bytes of a checkpoint file
inline void CheckpointInput(std::string_view bytes) {
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("tdes_checkpoint_fuzz_" + std::to_string(::getpid()) + ".ckpt");
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr) return;
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  try {
    const Checkpoint c = LoadCheckpoint(file);
    (void)CheckpointFromJson(CheckpointToJson(c), "round trip");
  } catch (const UsageError&) {
  }
  std::filesystem::remove(file);
}

// a results CSV; tables that parse also go through the statistics (few bootstrap reps)
inline void ResultsCsvInput(std::string_view text) {
  try {
    const ResultsTable table = ParseResultsCsv(text, "fuzz.csv");
    if (table.rows > 2000) return;  // the bootstrap's cost, not its correctness
    StatsOptions o;
    o.reps = 20;
    o.profile_reps = 20;
    o.profile_points = 5;
    (void)ComputeStats(table, o);
  } catch (const UsageError&) {
  }
}

}  // namespace tdes::fuzz
