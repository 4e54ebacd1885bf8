// Replays every input kept in tests/data/fuzz/<target>/ (crashes the fuzzers found, and fixed)
// through the fuzz targets' own code: each must work or be refused with UsageError.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fuzz/fuzz_inputs.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

int Replay(const std::string& target, void (*run)(std::string_view)) {
  const fs::path dir = fs::path(TDES_TEST_DATA_DIR) / "fuzz" / target;
  int n = 0;
  if (!fs::is_directory(dir)) return n;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW(run(bytes));
    ++n;
  }
  return n;
}

TEST(FuzzRegression, KeptInputsWorkOrAreRefusedCleanly) {
  EXPECT_GE(Replay("config_fuzz", fuzz::ConfigInput), 1);
  EXPECT_GE(Replay("checkpoint_fuzz", fuzz::CheckpointInput), 1);
  EXPECT_GE(Replay("results_csv_fuzz", fuzz::ResultsCsvInput), 1);
}

}  // namespace
}  // namespace tdes
