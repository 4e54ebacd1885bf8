// Run folders, shared by tdes-train and tdes-refine.
//
// A run folder holds config.yaml (the resolved config), checkpoints/, a log file,
// metrics.jsonl (one JSON object per line), the marker tdes-run.json naming the kind of run
// that made it, and run.lock, the advisory lock (flock) its run holds for its whole life.
//
// Rules, checked by CheckRunFolder before anything is touched:
// - an existing non-empty folder is reused only with resume (which needs
//   checkpoints/latest.ckpt and a folder of the same kind) or replaced only with force;
//   resume and force exclude each other; a path that exists and is not a folder is an error,
//   and so is an out path under a regular file or with a name longer than the filesystem takes;
// - force replaces only a run folder of the same kind (its marker, or for folders made before
//   markers existed, its config.yaml and <kind>.log), never the working directory or one of its
//   ancestors, never a folder holding a file the run reads (tdes-refine's --from);
// - a folder whose lock is held by a live run is refused, naming the holder's pid.
// RunFolder then takes the folder once every other input has validated: the old folder of a
// force is moved aside (renamed to a hidden sibling) and removed only when Started() says the new
// run is under way; until then a failure puts it back.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tdes/core/config.h"

namespace spdlog::sinks {
class sink;
}

namespace tdes {

enum class RunKind { kTrain, kRefine };

// "train" or "refine"
std::string RunKindName(RunKind kind);

struct RunFolderRequest {
  std::filesystem::path out;
  RunKind kind = RunKind::kTrain;
  bool resume = false;
  bool force = false;
  // files the run reads (the checkpoint tdes-refine refines): force never replaces a folder
  // holding one of them
  std::vector<std::filesystem::path> reads;
  // try the folder's lock (off on the MPI ranks that never take it)
  bool probe_lock = true;
};

// Checks the folder rules above without creating, changing or locking anything for long;
// UsageError names what is wrong.
void CheckRunFolder(const RunFolderRequest& request);

// Owns a run folder for a run's life: the lock, the marker, checkpoints/ and config.yaml.
class RunFolder {
 public:
  // Checks the rules again, takes the lock (UsageError naming the holder if another run has it),
  // moves a forced folder aside, then creates the folder, its marker and checkpoints/ and
  // (re)writes config.yaml from config.
  RunFolder(const RunFolderRequest& request, const Config& config);
  // Releases the lock. Before Started(): removes what this object created and moves a forced
  // folder back.
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  // The run is under way: the folder a force replaced is removed now.
  void Started();

 private:
  void Release();

  RunFolderRequest request_;
  int lock_fd_ = -1;
  int old_lock_fd_ = -1;
  std::filesystem::path aside_;  // the replaced folder, while it waits for Started()
  bool created_ = false;         // out itself was made here
  bool started_ = false;
};

// The metrics lines of a run stopped at `end`: the lines whose integer `key` is below end (a
// crashed run may have logged past its checkpoint). A line that is not a JSON object with that
// integer key is a UsageError naming file:line, except a torn final line (no newline at its end,
// what a write cut short leaves), which is dropped with a warning. Changes nothing.
struct MetricsPrefix {
  std::string text;           // the kept lines
  double wall_seconds = 0.0;  // of the last kept line (0 when none)
};
MetricsPrefix ReadMetricsPrefix(const std::filesystem::path& file, const std::string& key,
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
