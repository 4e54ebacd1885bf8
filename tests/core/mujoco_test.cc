#include "tdes/core/mujoco.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tdes/core/error.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

TEST(Mujoco, AnErrorThrowsInsteadOfPromptingOrWritingALog) {
  InstallMujocoHandlers();
  const fs::path cwd = fs::current_path();
  const fs::path dir =
      fs::temp_directory_path() / ("tdes_mujoco_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::current_path(dir);
  try {
    mju_error("something broke");
    ADD_FAILURE() << "mju_error returned";
  } catch (const RuntimeError& e) {
    EXPECT_EQ(std::string(e.what()), "mujoco: something broke");
  }
  EXPECT_FALSE(fs::exists(dir / "MUJOCO_LOG.TXT"));
  fs::current_path(cwd);
  fs::remove_all(dir);
}

TEST(Mujoco, AnAllocationFailureInMakeDataIsARuntimeError) {
  // a model whose data needs about 240 MB, made under an address-space limit it cannot fit
  const fs::path xml =
      fs::temp_directory_path() / ("tdes_mujoco_big_" + std::to_string(::getpid()) + ".xml");
  std::ofstream(xml) << "<mujoco><size nstack=\"30000000\"/><worldbody><body><freejoint/>"
                        "<geom size=\"0.1\"/></body></worldbody></mujoco>";
  const SharedModel model = LoadModel(xml);
  fs::remove(xml);
  const auto make_under_a_limit = [&model] {
    long pages = 0, resident = 0;
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (f == nullptr || std::fscanf(f, "%ld %ld", &pages, &resident) != 2) std::_Exit(6);
    std::fclose(f);
    rlimit limit{};
    limit.rlim_cur = limit.rlim_max =
        static_cast<rlim_t>(pages) * static_cast<rlim_t>(::getpagesize()) + (64 << 20);
    setrlimit(RLIMIT_AS, &limit);
    try {
      MakeData(model.get());
    } catch (const RuntimeError& e) {
      std::_Exit(std::string(e.what()).rfind("mujoco: ", 0) == 0 ? 3 : 4);
    }
    std::_Exit(5);
  };
  EXPECT_EXIT(make_under_a_limit(), ::testing::ExitedWithCode(3), "");
}

}  // namespace
}  // namespace tdes
