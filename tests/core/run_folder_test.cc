#include "tdes/core/run_folder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tdes/core/error.h"
#include "tdes/env/task_config.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("tdes_run_folder_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

RunFolderRequest Request(const fs::path& out, bool resume, bool force,
                         RunKind kind = RunKind::kTrain) {
  RunFolderRequest r;
  r.out = out;
  r.kind = kind;
  r.resume = resume;
  r.force = force;
  return r;
}

std::string ErrorOf(const RunFolderRequest& r) {
  try {
    CheckRunFolder(r);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

std::string ErrorOf(const fs::path& out, bool resume, bool force) {
  return ErrorOf(Request(out, resume, force));
}

const Config& TestConfig() {
  static const Config cfg = ParseConfig("task: reach\nseed: 7\n", "test.yaml", {}, CheckTaskConfig);
  return cfg;
}

// a finished train run folder made by RunFolder
void MakeRun(const fs::path& out, RunKind kind = RunKind::kTrain) {
  RunFolder folder(Request(out, false, false, kind), TestConfig());
  folder.Started();
  std::ofstream(out / "checkpoints" / "latest.ckpt") << "c";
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
  fs::create_directories(out / "checkpoints");
  std::ofstream(out / "checkpoints" / "latest.ckpt") << "c";
  EXPECT_EQ(ErrorOf(out, true, false), "");
  EXPECT_NE(ErrorOf(out / "x", false, false).find("is not a folder"), std::string::npos);
  fs::remove_all(out);
}

TEST(RunFolder, RunFolderWritesMarkerLockAndConfig) {
  const fs::path out = FreshDir("prepare");
  MakeRun(out);
  EXPECT_TRUE(fs::is_directory(out / "checkpoints"));
  EXPECT_EQ(Read(out / "config.yaml"), ConfigToYaml(TestConfig()));
  EXPECT_NE(Read(out / "tdes-run.json").find("\"kind\":\"train\""), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "run.lock"));
  // resume keeps what is there
  {
    RunFolder folder(Request(out, true, false), TestConfig());
    folder.Started();
  }
  EXPECT_TRUE(fs::exists(out / "checkpoints" / "latest.ckpt"));
  fs::remove_all(out);
}

TEST(RunFolder, ForceReplacesOnlyARunFolderOfTheSameKind) {
  const fs::path out = FreshDir("force_kind");
  // a folder of someone's own files
  fs::create_directories(out);
  std::ofstream(out / "thesis.tex") << "mine";
  EXPECT_NE(ErrorOf(out, false, true).find("is not a tdes-train run folder"), std::string::npos);
  EXPECT_THROW(RunFolder(Request(out, false, true), TestConfig()), UsageError);
  EXPECT_EQ(Read(out / "thesis.tex"), "mine");
  fs::remove_all(out);
  // a refine run folder is not replaced by a train run, nor resumed by one
  MakeRun(out, RunKind::kRefine);
  EXPECT_NE(ErrorOf(out, false, true).find("it is a tdes-refine run folder"), std::string::npos);
  EXPECT_NE(ErrorOf(out, true, false).find("is a tdes-refine run folder, not a tdes-train one"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(Request(out, false, true, RunKind::kRefine)), "");
  fs::remove_all(out);
  // a folder made before markers: config.yaml beside train.log
  fs::create_directories(out);
  std::ofstream(out / "config.yaml") << "task: reach\n";
  std::ofstream(out / "train.log") << "";
  EXPECT_EQ(ErrorOf(out, false, true), "");
  fs::remove_all(out);
}

TEST(RunFolder, ForceNeverReplacesTheWorkingDirectoryOrAFolderItReads) {
  const fs::path out = FreshDir("force_cwd");
  MakeRun(out);
  const fs::path cwd = fs::current_path();
  fs::create_directories(out / "sub");
  fs::current_path(out / "sub");
  EXPECT_NE(ErrorOf(out, false, true).find("is the working directory or holds it"),
            std::string::npos);
  fs::current_path(out);
  EXPECT_NE(ErrorOf(".", false, true).find("is the working directory or holds it"),
            std::string::npos);
  fs::current_path(cwd);
  RunFolderRequest r = Request(out, false, true, RunKind::kTrain);
  r.reads = {out / "checkpoints" / "latest.ckpt"};
  EXPECT_NE(ErrorOf(r).find("which this run reads"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "checkpoints" / "latest.ckpt"));
  fs::remove_all(out);
}

TEST(RunFolder, ForceMovesTheOldFolderAsideUntilTheRunStarts) {
  const fs::path out = FreshDir("force_aside");
  MakeRun(out);
  std::ofstream(out / "metrics.jsonl") << "old\n";
  {
    // the new run fails before it starts: the old folder comes back
    RunFolder folder(Request(out, false, true), TestConfig());
    EXPECT_FALSE(fs::exists(out / "metrics.jsonl"));
  }
  EXPECT_EQ(Read(out / "metrics.jsonl"), "old\n");
  {
    RunFolder folder(Request(out, false, true), TestConfig());
    folder.Started();
  }
  EXPECT_FALSE(fs::exists(out / "metrics.jsonl"));
  EXPECT_FALSE(fs::exists(out / "checkpoints" / "latest.ckpt"));
  // nothing is left beside it
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find("." + out.filename().string() + ".replaced"),
              std::string::npos);
  }
  fs::remove_all(out);
}

TEST(RunFolder, AFailedNewRunLeavesNothing) {
  const fs::path out = FreshDir("fresh_fail");
  { RunFolder folder(Request(out, false, false), TestConfig()); }
  EXPECT_FALSE(fs::exists(out));
}

TEST(RunFolder, ALiveRunOwnsItsFolder) {
  const fs::path out = FreshDir("lock");
  MakeRun(out);
  RunFolder live(Request(out, true, false), TestConfig());
  live.Started();
  const std::string pid = "pid " + std::to_string(::getpid());
  for (const auto& [resume, force] :
       {std::pair{true, false}, std::pair{false, true}, std::pair{false, false}}) {
    const std::string e = ErrorOf(out, resume, force);
    EXPECT_NE(e.find("is in use by a live run (" + pid), std::string::npos) << e;
  }
  EXPECT_THROW(RunFolder(Request(out, true, false), TestConfig()), UsageError);
  fs::remove_all(out);
}

TEST(RunFolder, OutUnderAFileOrWithTooLongANameIsRefused) {
  const fs::path out = FreshDir("outpath");
  fs::create_directories(out);
  std::ofstream(out / "file") << "x";
  EXPECT_NE(ErrorOf(out / "file" / "run", false, false).find("which is a file, not a folder"),
            std::string::npos);
  EXPECT_NE(ErrorOf(out / std::string(300, 'a'), false, false).find("300 bytes long"),
            std::string::npos);
  fs::remove_all(out);
}

TEST(RunFolder, MetricsPrefixKeepsLinesBeforeTheEnd) {
  const fs::path out = FreshDir("metrics");
  fs::create_directories(out);
  const fs::path file = out / "metrics.jsonl";
  std::ofstream(file) << "{\"generation\": 0, \"wall_seconds\": 1.5}\n"
                      << "{\"generation\": 1, \"wall_seconds\": 2.5}\n"
                      << "{\"generation\": 2, \"wall_seconds\": 3.5}\n";
  MetricsPrefix p = ReadMetricsPrefix(file, "generation", 2);
  EXPECT_EQ(p.wall_seconds, 2.5);
  EXPECT_EQ(
      p.text,
      "{\"generation\": 0, \"wall_seconds\": 1.5}\n{\"generation\": 1, \"wall_seconds\": 2.5}\n");
  // a torn final line (no newline) is what a cut-short write leaves: dropped
  std::ofstream(file, std::ios::app) << "{\"generation\": 3, \"wall";
  p = ReadMetricsPrefix(file, "generation", 10);
  EXPECT_EQ(p.wall_seconds, 3.5);
  EXPECT_EQ(p.text.size(), 117u);
  fs::remove_all(out);
}

TEST(RunFolder, ADamagedMetricsLineIsAnErrorNamingIt) {
  const fs::path out = FreshDir("metrics_torn");
  fs::create_directories(out);
  const fs::path file = out / "metrics.jsonl";
  std::ofstream(file) << "{\"generation\": 0, \"wall_seconds\": 1.5}\n"
                      << "{\"generation\": 1, \"wall\n"
                      << "{\"generation\": 2, \"wall_seconds\": 3.5}\n";
  try {
    ReadMetricsPrefix(file, "generation", 10);
    ADD_FAILURE() << "no error";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.jsonl:2: damaged metrics line"),
              std::string::npos)
        << e.what();
  }
  // another run kind's lines are damaged lines too
  std::ofstream(file) << "{\"iteration\": 1}\n";
  EXPECT_THROW(ReadMetricsPrefix(file, "generation", 10), UsageError);
  fs::remove_all(out);
}

}  // namespace
}  // namespace tdes
