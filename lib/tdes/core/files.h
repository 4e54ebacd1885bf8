// Checks on the files a tool is given to read, and the one atomic file writer.
#pragma once

#include <filesystem>
#include <string>

namespace tdes {

// UsageError when path exists and is not a regular file: a folder, a device or a pipe is named as
// such ("<path>: is a folder, expected a <what> file"). A missing path passes (the reader's own
// "cannot open" message names it).
void RequireRegularFile(const std::filesystem::path& path, const std::string& what);

// Writes bytes to path atomically (temp file in the same folder, fsync, rename, fsync folder):
// readers see the old file or the whole new one. Throws RuntimeError("cannot write <path>: ...").
void WriteFileAtomic(const std::filesystem::path& path, const std::string& bytes);

}  // namespace tdes
