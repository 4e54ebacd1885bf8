// RAII handles and loading helpers around the MuJoCo 2.2 C API.
//
// One mjModel is loaded per task and shared read-only by all envs (one mjData each); this is
// MuJoCo's model/data split and the only thread model 2.2 supports. Anything that needs a
// newer MuJoCo API stays in this file so that an upgrade touches one place.
#pragma once

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace tdes {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;
using SharedModel = std::shared_ptr<const mjModel>;

// Directory of the MJCF assets: $TDES_ASSET_DIR if set, else the source tree's assets/.
std::filesystem::path AssetDir();

// Loads and compiles an MJCF file; throws UsageError naming the file and MuJoCo's message.
// Loads are serialized (the 2.2 loader keeps global state).
SharedModel LoadModel(const std::filesystem::path& xml);

MjDataPtr MakeData(const mjModel* m);

// Installs process-wide MuJoCo warning and error hooks once: warnings are counted and logged.
void InstallMujocoHandlers();
// Number of warnings MuJoCo reported through its global hook since start.
long MujocoWarningCount();
// Sum of mjData's own warning counters (contact overflow, bad qacc, ...).
int DataWarningCount(const mjData* d);

// Id of a named object; throws UsageError naming the missing object and model.
int RequireId(const mjModel* m, mjtObj type, std::string_view name);

}  // namespace tdes
