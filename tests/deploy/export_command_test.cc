#include "tdes/deploy/export_command.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tdes/core/error.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

class ExportFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("tdes_export_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  void Write(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
  }
  std::string ErrorOf(const fs::path& out, bool force) {
    try {
      CheckExportFolder(out, force);
    } catch (const UsageError& e) {
      return e.what();
    }
    return "";
  }

  fs::path root_;
};

TEST_F(ExportFolder, NewFolderInAnExistingOne) {
  EXPECT_EQ(ErrorOf(root_ / "new", false), "");
  EXPECT_EQ(ErrorOf((root_ / "new").string() + "/", false), "");
  EXPECT_NE(ErrorOf(root_ / "no" / "new", false)
                .find("its folder " + (root_ / "no").string() + " does not exist"),
            std::string::npos);
  EXPECT_NE(ErrorOf(root_ / std::string(256, 'x'), false).find("longer than 255 bytes"),
            std::string::npos);
}

TEST_F(ExportFolder, AnExistingFolderNeedsForce) {
  Write(root_ / "old" / "policy.onnx", "onnx");
  Write(root_ / "old" / "policy.json", R"({"format": "tdes-policy-export", "version": 1})");
  EXPECT_NE(ErrorOf(root_ / "old", false).find("exists (--force"), std::string::npos);
  EXPECT_EQ(ErrorOf(root_ / "old", true), "");
  EXPECT_EQ(ErrorOf((root_ / "old").string() + "//", true), "");
  fs::create_directory(root_ / "empty");
  EXPECT_NE(ErrorOf(root_ / "empty", false).find("exists"), std::string::npos);
  EXPECT_EQ(ErrorOf(root_ / "empty", true), "");
}

TEST_F(ExportFolder, ForceNeverReplacesAFolderOfOtherFiles) {
  Write(root_ / "mine" / "policy.onnx", "onnx");
  Write(root_ / "mine" / "policy.json", R"({"format": "tdes-policy-export"})");
  Write(root_ / "mine" / "notes.txt", "mine");
  Write(root_ / "lookalike" / "policy.json", R"({"format": "something else"})");
  Write(root_ / "onnx_only" / "policy.onnx", "onnx");
  Write(root_ / "broken" / "policy.json", "{");
  for (const char* name : {"mine", "lookalike", "onnx_only", "broken"}) {
    EXPECT_NE(ErrorOf(root_ / name, true).find("holds files an export did not write"),
              std::string::npos)
        << name;
  }
  Write(root_ / "file", "x");
  EXPECT_NE(ErrorOf(root_ / "file", true).find("exists and is not a folder"), std::string::npos);
  fs::create_directory_symlink(root_ / "mine", root_ / "link");
  EXPECT_NE(ErrorOf(root_ / "link", true).find("exists and is not a folder"), std::string::npos);
}

TEST_F(ExportFolder, ForceNeverReplacesTheWorkingDirectory) {
  fs::create_directory(root_ / "here");
  const fs::path cwd = fs::current_path();
  fs::current_path(root_ / "here");
  const std::string dot = ErrorOf(".", true), parent = ErrorOf(root_, true);
  fs::current_path(cwd);
  EXPECT_NE(dot.find("working directory"), std::string::npos) << dot;
  EXPECT_NE(parent.find("working directory"), std::string::npos) << parent;
}

// the replace judges the folder again after moving it aside: one that changed since the check
// (another process, a user) is put back as it was, never deleted
TEST_F(ExportFolder, AFolderThatChangedSinceTheCheckIsPutBackNotDeleted) {
  Write(root_ / "out" / "policy.onnx", "old onnx");
  Write(root_ / "out" / "policy.json", R"({"format": "tdes-policy-export"})");
  ASSERT_EQ(ErrorOf(root_ / "out", true), "");
  Write(root_ / "out" / "results.csv", "a user's file");  // after the check
  try {
    WriteExportFolder(root_ / "out", "new onnx", "{}");
    ADD_FAILURE() << "replaced a folder holding a user's file";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("changed during the export"), std::string::npos)
        << e.what();
  }
  std::ifstream kept(root_ / "out" / "results.csv");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(kept), {}), "a user's file");
  std::ifstream onnx(root_ / "out" / "policy.onnx");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(onnx), {}), "old onnx");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(root_)) entries += e.path().filename() != "out";
  EXPECT_EQ(entries, 0) << "staging folders left behind";
}

TEST_F(ExportFolder, AnExportFolderIsReplacedWhole) {
  Write(root_ / "out" / "policy.onnx", "old onnx");
  Write(root_ / "out" / "policy.json", R"({"format": "tdes-policy-export"})");
  WriteExportFolder(root_ / "out", "new onnx", R"({"format": "tdes-policy-export"})");
  std::ifstream onnx(root_ / "out" / "policy.onnx");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(onnx), {}), "new onnx");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(root_)) entries += e.path().filename() != "out";
  EXPECT_EQ(entries, 0) << "staging folders left behind";
}

}  // namespace
}  // namespace tdes
