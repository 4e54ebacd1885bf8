#include "tdes/core/run_folder.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tdes/core/checkpoint.h"
#include "tdes/core/error.h"

namespace tdes {

namespace fs = std::filesystem;
using json = nlohmann::json;

void CheckRunFolder(const fs::path& out, bool resume, bool force) {
  if (resume && force) throw UsageError("--resume and --force exclude each other");
  if (resume) {
    if (!fs::exists(out / "checkpoints" / "latest.ckpt")) {
      throw UsageError("--resume: " + (out / "checkpoints" / "latest.ckpt").string() +
                       " does not exist (nothing to resume)");
    }
    return;
  }
  const bool exists = fs::exists(out);
  if (exists && !fs::is_directory(out)) throw UsageError(out.string() + " exists and is not a folder");
  if (exists && !fs::is_empty(out) && !force) {
    throw UsageError("run folder " + out.string() +
                     " already exists (use --resume to continue it or --force to overwrite it)");
  }
}

void PrepareRunFolder(const fs::path& out, const Config& config, bool resume, bool force) {
  if (!resume && force && fs::exists(out)) fs::remove_all(out);
  fs::create_directories(out / "checkpoints");
  WriteFileAtomic(out / "config.yaml", ConfigToYaml(config));
}

double TruncateMetrics(const fs::path& file, const std::string& key, std::int64_t end) {
  std::ifstream in(file);
  std::string text;
  double wall = 0.0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    json j;
    try {
      j = json::parse(line);
    } catch (const json::exception&) {
      break;  // a torn last line
    }
    if (!j.contains(key) || !j[key].is_number_integer() || j[key].get<std::int64_t>() >= end) {
      break;
    }
    if (j.contains("wall_seconds") && j["wall_seconds"].is_number()) {
      wall = j["wall_seconds"].get<double>();
    }
    text += line + "\n";
  }
  in.close();
  WriteFileAtomic(file, text);
  return wall;
}

RunLogFile::RunLogFile(const fs::path& path)
    : sink_(std::make_shared<spdlog::sinks::basic_file_sink_mt>(path.string())) {
  spdlog::default_logger()->sinks().push_back(sink_);
}

RunLogFile::~RunLogFile() { std::erase(spdlog::default_logger()->sinks(), sink_); }

}  // namespace tdes
