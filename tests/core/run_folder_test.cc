#include "tdes/core/run_folder.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>
#include <string>

#include "tdes/core/error.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("tdes_run_folder_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ErrorOf(const fs::path& out, bool resume, bool force) {
  try {
    CheckRunFolder(out, resume, force);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(RunFolder, CheckEnforcesResumeAndForceRules) {
  const fs::path out = FreshDir("check");
  EXPECT_EQ(ErrorOf(out, false, false), "");  // a new folder
  EXPECT_NE(ErrorOf(out, true, false).find("nothing to resume"), std::string::npos);
  EXPECT_NE(ErrorOf(out, true, true).find("exclude each other"), std::string::npos);
  fs::create_directories(out);
  EXPECT_EQ(ErrorOf(out, false, false), "");  // empty folders are reused
  std::ofstream(out / "x") << "1";
  EXPECT_NE(ErrorOf(out, false, false).find("already exists (use --resume"), std::string::npos);
  EXPECT_EQ(ErrorOf(out, false, true), "");
  fs::create_directories(out / "checkpoints");
  std::ofstream(out / "checkpoints" / "latest.ckpt") << "c";
  EXPECT_EQ(ErrorOf(out, true, false), "");
  EXPECT_NE(ErrorOf(out / "x", false, false).find("is not a folder"), std::string::npos);
  fs::remove_all(out);
}

TEST(RunFolder, PrepareWritesConfigAndForceClearsTheFolder) {
  const fs::path out = FreshDir("prepare");
  const Config cfg = ParseConfig("task: reach\nseed: 7\n", "test.yaml");
  fs::create_directories(out);
  std::ofstream(out / "stale.txt") << "old";
  PrepareRunFolder(out, cfg, false, true);
  EXPECT_FALSE(fs::exists(out / "stale.txt"));
  EXPECT_TRUE(fs::is_directory(out / "checkpoints"));
  EXPECT_EQ(Read(out / "config.yaml"), ConfigToYaml(cfg));
  // resume keeps what is there
  std::ofstream(out / "checkpoints" / "latest.ckpt") << "c";
  PrepareRunFolder(out, cfg, true, false);
  EXPECT_TRUE(fs::exists(out / "checkpoints" / "latest.ckpt"));
  fs::remove_all(out);
}

TEST(RunFolder, TruncateMetricsKeepsLinesBeforeTheEnd) {
  const fs::path out = FreshDir("metrics");
  fs::create_directories(out);
  const fs::path file = out / "metrics.jsonl";
  std::ofstream(file) << "{\"generation\": 0, \"wall_seconds\": 1.5}\n"
                      << "{\"generation\": 1, \"wall_seconds\": 2.5}\n"
                      << "{\"generation\": 2, \"wall_seconds\": 3.5}\n";
  EXPECT_EQ(TruncateMetrics(file, "generation", 2), 2.5);
  EXPECT_EQ(Read(file),
            "{\"generation\": 0, \"wall_seconds\": 1.5}\n{\"generation\": 1, \"wall_seconds\": 2.5}\n");
  // a torn last line ends the kept part
  std::ofstream(file, std::ios::app) << "{\"generation\": 2, \"wall";
  EXPECT_EQ(TruncateMetrics(file, "generation", 10), 2.5);
  EXPECT_EQ(Read(file).size(), 78u);
  EXPECT_EQ(TruncateMetrics(file, "iteration", 10), 0.0);  // another key: nothing kept
  EXPECT_EQ(Read(file), "");
  fs::remove_all(out);
}

}  // namespace
}  // namespace tdes
