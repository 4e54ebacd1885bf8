#include "tdes/core/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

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

// on any failure (a full disk, a file-size limit) the temp file is removed and the previous file
// at path is left as it was
void WriteFileAtomic(const std::filesystem::path& path, const std::string& bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RuntimeError("cannot write " + path.string() + ": " + std::strerror(errno));
  // on any failure the temp file goes and the previous file stays as it was
  const auto fail = [&](const std::string& what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw RuntimeError("cannot " + what + " " + path.string() + ": " + std::strerror(err));
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write", errno);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("flush", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw RuntimeError("cannot flush " + path.string() + ": " + std::strerror(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw RuntimeError("cannot rename " + tmp.string() + " to " + path.string() + ": " +
                       std::strerror(err));
  }
  // make the rename itself durable
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace tdes
