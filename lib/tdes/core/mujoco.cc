#include "tdes/core/mujoco.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdlib>
#include <mutex>

#include "tdes/core/error.h"

namespace tdes {
namespace {

std::atomic<long> g_warning_count{0};
std::mutex g_load_mutex;

void OnMujocoWarning(const char* msg) {
  g_warning_count.fetch_add(1, std::memory_order_relaxed);
  spdlog::warn("mujoco: {}", msg);
}

// MuJoCo's default handler prints "Press Enter to exit", waits on stdin and writes
// MUJOCO_LOG.TXT into the working directory; mju_error's callers never continue after it, so
// the error leaves through a C++ exception the apps report (exit 1, one line)
[[noreturn]] void OnMujocoError(const char* msg) {
  throw RuntimeError(std::string("mujoco: ") + msg);
}

}  // namespace

std::filesystem::path AssetDir() {
  if (const char* env = std::getenv("TDES_ASSET_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return TDES_ASSET_DIR;
}

SharedModel LoadModel(const std::filesystem::path& xml) {
  InstallMujocoHandlers();
  if (!std::filesystem::exists(xml)) {
    throw UsageError("missing asset: " + xml.string() +
                     " (set TDES_ASSET_DIR to the folder holding franka/)");
  }
  char error[1024] = "";
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> lock(g_load_mutex);
    m = mj_loadXML(xml.c_str(), nullptr, error, sizeof(error));
  }
  if (m == nullptr) {
    throw UsageError("cannot load " + xml.string() + ": " + error);
  }
  if (error[0] != '\0') {
    spdlog::warn("mujoco: loading {}: {}", xml.string(), error);
    g_warning_count.fetch_add(1, std::memory_order_relaxed);
  }
  return SharedModel(m, MjModelDeleter());
}

MjDataPtr MakeData(const mjModel* m) {
  mjData* d = mj_makeData(m);
  if (d == nullptr) throw RuntimeError("mj_makeData failed");
  return MjDataPtr(d);
}

void InstallMujocoHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_warning = OnMujocoWarning;
    mju_user_error = OnMujocoError;
  });
}

long MujocoWarningCount() { return g_warning_count.load(std::memory_order_relaxed); }

int DataWarningCount(const mjData* d) {
  int total = 0;
  for (int i = 0; i < mjNWARNING; ++i) total += d->warning[i].number;
  return total;
}

int RequireId(const mjModel* m, mjtObj type, std::string_view name) {
  const int id = mj_name2id(m, type, std::string(name).c_str());
  if (id < 0) {
    throw UsageError("model has no " + std::string(mju_type2Str(type)) + " named '" +
                     std::string(name) + "'");
  }
  return id;
}

}  // namespace tdes
