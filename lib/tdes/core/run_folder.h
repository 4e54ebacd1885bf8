// Run folders, shared by tdes-train and tdes-refine.
//
// Rules: an existing non-empty folder is reused only with resume (which needs
// checkpoints/latest.ckpt) or force (which deletes it first); resume and force exclude each
// other; a path that exists and is not a folder is an error. A run folder holds config.yaml
// (the resolved config), checkpoints/, a log file and metrics.jsonl, one JSON object per line.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "tdes/core/config.h"

namespace spdlog::sinks {
class sink;
}

namespace tdes {

// Checks the folder rules without touching anything: UsageError when out exists (non-empty)
// without resume/force, or resume finds no checkpoints/latest.ckpt.
void CheckRunFolder(const std::filesystem::path& out, bool resume, bool force);

// Makes the folder ready after CheckRunFolder: without resume, force deletes an existing
// folder; then out/checkpoints is created and out/config.yaml (re)written from config.
void PrepareRunFolder(const std::filesystem::path& out, const Config& config, bool resume,
                      bool force);

// Keeps the metrics lines whose integer `key` is below `end` (a crashed run may have logged
// past its checkpoint), stopping at the first torn or foreign line; rewrites the file and
// returns the wall_seconds of the last kept line (0 when none).
double TruncateMetrics(const std::filesystem::path& file, const std::string& key,
                       std::int64_t end);

// Mirrors the default spdlog logger into a file (appending) for its lifetime.
class RunLogFile {
 public:
  explicit RunLogFile(const std::filesystem::path& path);
  ~RunLogFile();
  RunLogFile(const RunLogFile&) = delete;
  RunLogFile& operator=(const RunLogFile&) = delete;

 private:
  std::shared_ptr<spdlog::sinks::sink> sink_;
};

}  // namespace tdes
