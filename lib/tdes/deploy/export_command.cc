#include "tdes/deploy/export_command.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "tdes/core/checkpoint.h"
#include "tdes/core/error.h"
#include "tdes/core/files.h"
#include "tdes/deploy/onnx_policy.h"
#include "tdes/deploy/policy_metadata.h"
#include "tdes/env/registry.h"
#include "tdes/eval/checkpoint_policy.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMaxNameBytes = 255;

// the folder a path names, without trailing separators ("out/" is "out")
fs::path FolderPath(const fs::path& path) {
  fs::path p = path;
  while (p.has_parent_path() && !p.has_filename() && p != p.root_path()) p = p.parent_path();
  return p;
}

// a folder that an export made: nothing but its two files, policy.json of the export's format
bool IsExportFolder(const fs::path& dir) {
  const std::set<std::string> ours = {kExportOnnxFile, kExportMetadataFile};
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    if (!ours.contains(e.path().filename().string()) || !e.is_regular_file(ec) ||
        e.is_symlink(ec)) {
      return false;
    }
  }
  if (ec) return false;
  const fs::path metadata = dir / kExportMetadataFile;
  if (!fs::exists(metadata)) return fs::is_empty(dir, ec) && !ec;
  std::ifstream in(metadata);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.value("format", "") == kPolicyMetadataFormat;
}

// out is the working directory or one of its ancestors
bool HoldsWorkingDirectory(const fs::path& out) {
  std::error_code ec;
  const fs::path dir = fs::weakly_canonical(out, ec);
  const fs::path cwd = fs::current_path(ec);
  if (ec) return false;
  auto d = dir.begin(), c = cwd.begin();
  for (; d != dir.end() && c != cwd.end(); ++d, ++c) {
    if (*d != *c) return false;
  }
  return d == dir.end();
}

std::string FileSize(const fs::path& path) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  return ec ? "?" : std::to_string(bytes);
}

}  // namespace

void CheckExportFolder(const fs::path& given, bool force) {
  const std::string name = "--out " + given.string();
  if (given.empty()) throw UsageError("export needs --out DIR");
  const fs::path out = FolderPath(given);
  if (out.filename().string().size() > kMaxNameBytes) {
    throw UsageError(name + ": the folder's name is longer than " + std::to_string(kMaxNameBytes) +
                     " bytes");
  }
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(out, ec);
  if (!fs::exists(st)) {
    const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, ec)) {
      throw UsageError(name + ": its folder " + parent.string() + " does not exist");
    }
    if (::access(parent.c_str(), W_OK | X_OK) != 0) {
      throw UsageError(name + ": its folder " + parent.string() + " is not writable");
    }
    return;
  }
  if (!fs::is_directory(st)) throw UsageError(name + ": exists and is not a folder");
  if (!force) {
    throw UsageError(name + ": exists (--force replaces a folder that tdes-eval export made)");
  }
  if (HoldsWorkingDirectory(out)) {
    throw UsageError(name + ": is the working directory or one of its ancestors");
  }
  if (!IsExportFolder(out)) {
    throw UsageError(name + ": holds files an export did not write (--force replaces only a " +
                     "folder of policy.onnx and a tdes-eval export policy.json)");
  }
}

void WriteExportFolder(const fs::path& out, const std::string& onnx, const std::string& metadata) {
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  const fs::path staging = parent / (".tdes-export-" + std::to_string(::getpid()));
  const fs::path aside = staging.string() + ".old";
  std::error_code ec;
  if (!fs::create_directory(staging, ec) || ec) {
    throw RuntimeError("cannot create " + staging.string() + ": " +
                       (ec ? ec.message() : "it exists"));
  }
  bool moved_aside = false;
  try {
    WriteFileAtomic(staging / kExportOnnxFile, onnx);
    WriteFileAtomic(staging / kExportMetadataFile, metadata);
    if (fs::exists(fs::symlink_status(out))) {
      fs::rename(out, aside);
      moved_aside = true;
      // out may have changed since CheckExportFolder: what was moved aside is judged again, under
      // a name only this process uses, before anything can delete it
      if (fs::is_symlink(fs::symlink_status(aside)) || !fs::is_directory(aside) ||
          !IsExportFolder(aside)) {
        throw RuntimeError(out.string() +
                           " changed during the export and now holds files an export did not "
                           "write; it is left as it was");
      }
    }
    fs::rename(staging, out);
  } catch (const std::exception& e) {
    if (moved_aside) fs::rename(aside, out, ec);
    fs::remove_all(staging, ec);
    if (dynamic_cast<const RuntimeError*>(&e) != nullptr) throw;
    throw RuntimeError("cannot write " + out.string() + ": " + e.what());
  }
  if (moved_aside) fs::remove_all(aside, ec);
}

int RunExportCommand(const ExportCommand& command) {
  if (command.checkpoint.empty()) throw UsageError("export needs --checkpoint C");
  RequireRegularFile(command.checkpoint, "checkpoint");
  const Checkpoint ckpt = LoadCheckpoint(command.checkpoint);
  const TaskEntry& task = FindTask(ckpt.task);
  RequireCheckpointFitsTask(ckpt, task, command.checkpoint);
  RequireCheckpointTermsMatch(ckpt, task.spec, command.checkpoint);
  CheckOnnxExportable(ckpt, command.checkpoint);
  CheckExportFolder(command.out, command.force);

  const auto env = task.make(LoadTaskModel(task));
  const std::string digest = FileHash(command.checkpoint);
  const nlohmann::ordered_json metadata = PolicyMetadata(ckpt, *env, command.checkpoint, digest);
  const std::string onnx = PolicyToOnnx(ckpt, {{"tdes_task", ckpt.task},
                                               {"tdes_checkpoint_digest", digest},
                                               {"tdes_metadata", kExportMetadataFile}});
  const fs::path out = FolderPath(command.out);
  WriteExportFolder(out, onnx, metadata.dump(2) + "\n");
  std::printf("%s: %s (%s bytes) and %s, task %s, obs %d -> actions %d\n", command.out.c_str(),
              kExportOnnxFile, FileSize(out / kExportOnnxFile).c_str(), kExportMetadataFile,
              ckpt.task.c_str(), ckpt.obs_dim, ckpt.action_dim);
  return 0;
}

}  // namespace tdes
