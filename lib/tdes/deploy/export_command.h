// tdes-eval export: a checkpoint's policy out of tdes, as DIR/policy.onnx (onnx_policy.h) and
// DIR/policy.json (policy_metadata.h).
//
// Folder rules, checked before anything is written (UsageError, exit 2, nothing created):
// - DIR's folder must exist; DIR itself must not, unless force;
// - force replaces only an export folder: a folder holding nothing but policy.onnx and a
//   policy.json of format "tdes-policy-export" (or nothing at all), never a folder of other
//   files, a link, the working directory or one of its ancestors.
// Both files are written (WriteFileAtomic) into a hidden folder beside DIR, .tdes-export-<pid>,
// which is then renamed to DIR; a replaced DIR is first renamed aside (.tdes-export-<pid>.old),
// judged again under that name (a DIR that changed since the check into anything but an export
// folder is put back untouched and the export fails), put back if the rename fails, and removed
// once the new folder is in place. A failure removes what the export wrote, so DIR is either the
// old folder or the whole new one.
#pragma once

#include <filesystem>
#include <string>

namespace tdes {

inline constexpr const char* kExportOnnxFile = "policy.onnx";
inline constexpr const char* kExportMetadataFile = "policy.json";

struct ExportCommand {
  std::string checkpoint;
  std::string out;
  bool force = false;
};

// UsageError unless `out` may be written by an export under the rules above.
void CheckExportFolder(const std::filesystem::path& out, bool force);

// Writes `onnx` and `metadata` as out/policy.onnx and out/policy.json the way described above
// (RuntimeError when it cannot, out as it was).
void WriteExportFolder(const std::filesystem::path& out, const std::string& onnx,
                       const std::string& metadata);

// Loads and checks the checkpoint, writes the folder, prints one line naming what it wrote.
int RunExportCommand(const ExportCommand& command);

}  // namespace tdes
