#include "tdes/core/files.h"

#include "tdes/core/error.h"

namespace tdes {

void RequireRegularFile(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) return;
  if (std::filesystem::is_directory(st)) {
    throw UsageError(path.string() + ": is a folder, expected a " + what + " file");
  }
  if (!std::filesystem::is_regular_file(st)) {
    throw UsageError(path.string() + ": is not a regular file (a device, pipe or socket), " +
                     "expected a " + what + " file");
  }
}

}  // namespace tdes
