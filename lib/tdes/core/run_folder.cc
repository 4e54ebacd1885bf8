#include "tdes/core/run_folder.h"

#include <fcntl.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tdes/core/checkpoint.h"
#include "tdes/core/error.h"
#include "tdes/core/files.h"

namespace tdes {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr const char* kMarker = "tdes-run.json";
constexpr const char* kMarkerFormat = "tdes-run-folder";
constexpr const char* kLock = "run.lock";

bool Exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

bool IsDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// the kind of run that made folder, or "" when it is not a tdes run folder
std::string FolderKind(const fs::path& folder) {
  std::ifstream in(folder / kMarker);
  if (in) {
    std::stringstream s;
    s << in.rdbuf();
    const json j = json::parse(s.str(), nullptr, false);
    if (j.is_object() && j.value("format", "") == kMarkerFormat && j.contains("kind") &&
        j["kind"].is_string()) {
      return j["kind"].get<std::string>();
    }
    return "";
  }
  // folders made before the marker: config.yaml beside the run's log
  for (const RunKind k : {RunKind::kTrain, RunKind::kRefine}) {
    const std::string name = RunKindName(k);
    if (fs::is_regular_file(folder / "config.yaml") &&
        fs::is_regular_file(folder / (name + ".log"))) {
      return name;
    }
  }
  return "";
}

std::string AppOf(const std::string& kind) { return "tdes-" + kind; }

fs::path Normal(const fs::path& p) {
  fs::path n = fs::weakly_canonical(fs::absolute(p));
  if (!n.has_filename() && n.has_parent_path() && n != n.root_path()) n = n.parent_path();
  return n;
}

// true when a is b or one of b's ancestors
bool Holds(const fs::path& a, const fs::path& b) {
  const fs::path x = Normal(a), y = Normal(b);
  return std::mismatch(x.begin(), x.end(), y.begin(), y.end()).first == x.end();
}

std::string ReadHolder(int fd) {
  char buf[128] = {};
  const ssize_t n = ::pread(fd, buf, sizeof(buf) - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "a process whose pid it has not written yet" : s;
}

[[noreturn]] void FailBusy(const fs::path& out, int fd) {
  const std::string holder = ReadHolder(fd);
  ::close(fd);
  throw UsageError("run folder " + out.string() + " is in use by a live run (" + holder +
                   " holds " + (out / kLock).string() +
                   "): wait for it to end or choose another --out");
}

// opens and locks out/run.lock; -1 when there is no lock file and create is false
int LockFolder(const fs::path& out, bool create) {
  const fs::path file = out / kLock;
  const int fd = ::open(file.c_str(), (create ? O_RDWR | O_CREAT : O_RDONLY) | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (!create && errno == ENOENT) return -1;
    throw RuntimeError("cannot open " + file.string() + ": " + std::strerror(errno));
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    if (errno == EWOULDBLOCK) FailBusy(out, fd);
    const std::string err = std::strerror(errno);
    ::close(fd);
    throw RuntimeError("cannot lock " + file.string() + ": " + err);
  }
  return fd;
}

void CheckOutPath(const fs::path& out) {
  if (out.empty()) throw UsageError("--out: empty path (expected a folder path)");
  for (const fs::path& part : out) {
    const std::string name = part.string();
    if (name.size() > NAME_MAX) {
      throw UsageError("--out: the name '" + name.substr(0, 32) + "...' is " +
                       std::to_string(name.size()) + " bytes long, more than the " +
                       std::to_string(NAME_MAX) + " a file name may have");
    }
  }
  const fs::path abs = fs::absolute(out);
  if (abs.string().size() >= PATH_MAX) {
    throw UsageError("--out: the path is " + std::to_string(abs.string().size()) +
                     " bytes long, more than the " + std::to_string(PATH_MAX - 1) +
                     " a path may have");
  }
  // the nearest existing ancestor must be a folder
  for (fs::path a = abs.parent_path(); !a.empty(); a = a.parent_path()) {
    std::error_code ec;
    const fs::file_status st = fs::status(a, ec);
    if (fs::exists(st)) {
      if (!fs::is_directory(st)) {
        throw UsageError("--out: " + out.string() + " lies under " + a.string() +
                         ", which is a file, not a folder");
      }
      break;
    }
    if (a == a.parent_path()) break;
  }
}

void CheckForce(const RunFolderRequest& r) {
  const std::string want = RunKindName(r.kind);
  const std::string kind = FolderKind(r.out);
  if (kind != want) {
    throw UsageError("--force: " + r.out.string() + " is not a " + AppOf(want) + " run folder (" +
                     (kind.empty() ? "it has no " + std::string(kMarker) + " marker"
                                   : "it is a " + AppOf(kind) + " run folder") +
                     "); --force replaces only a folder of the same kind: choose another --out");
  }
  if (Holds(r.out, fs::current_path())) {
    throw UsageError("--force: " + r.out.string() +
                     " is the working directory or holds it; it is never replaced");
  }
  for (const fs::path& read : r.reads) {
    if (!read.empty() && Holds(r.out, read)) {
      throw UsageError("--force: " + r.out.string() + " holds " + read.string() +
                       ", which this run reads; it is never replaced: choose another --out");
    }
  }
}

}  // namespace

std::string RunKindName(RunKind kind) { return kind == RunKind::kTrain ? "train" : "refine"; }

void CheckRunFolder(const RunFolderRequest& r) {
  if (r.resume && r.force) throw UsageError("--resume and --force exclude each other");
  CheckOutPath(r.out);
  const bool exists = Exists(r.out);
  if (exists && !IsDirectory(r.out))
    throw UsageError(r.out.string() + " exists and is not a folder");
  if (exists && r.probe_lock) {
    const int fd = LockFolder(r.out, false);
    if (fd >= 0) ::close(fd);
  }
  if (r.resume) {
    const fs::path latest = r.out / "checkpoints" / "latest.ckpt";
    if (!Exists(latest)) {
      throw UsageError("--resume: " + latest.string() + " does not exist (nothing to resume)");
    }
    const std::string want = RunKindName(r.kind);
    const std::string kind = FolderKind(r.out);
    if (!kind.empty() && kind != want) {
      throw UsageError("--resume: " + r.out.string() + " is a " + AppOf(kind) +
                       " run folder, not a " + AppOf(want) + " one (resume it with " + AppOf(kind) +
                       ")");
    }
    return;
  }
  if (exists && !fs::is_empty(r.out)) {
    if (!r.force) {
      throw UsageError("run folder " + r.out.string() +
                       " already exists (use --resume to continue it or --force to replace it)");
    }
    CheckForce(r);
  }
}

RunFolder::RunFolder(const RunFolderRequest& request, const Config& config) : request_(request) {
  // "runs/a/" names the folder "runs/a"
  if (!request_.out.has_filename() && request_.out.has_parent_path()) {
    request_.out = request_.out.parent_path();
  }
  CheckRunFolder(request_);
  const fs::path& out = request_.out;
  try {
    if (Exists(out) && !request_.resume && !fs::is_empty(out)) {
      // force: hold the old folder's lock while it is moved aside
      old_lock_fd_ = LockFolder(out, false);
      const fs::path abs = fs::absolute(out);
      aside_ = abs.parent_path() /
               ("." + abs.filename().string() + ".replaced-" + std::to_string(::getpid()));
      fs::rename(out, aside_);
    }
    if (!Exists(out)) {
      fs::create_directories(out);
      created_ = true;
    }
    lock_fd_ = LockFolder(out, true);
    const std::string holder =
        "pid " + std::to_string(::getpid()) + ", " + AppOf(RunKindName(request_.kind)) + "\n";
    if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, holder.data(), holder.size(), 0) !=
                                             static_cast<ssize_t>(holder.size())) {
      throw RuntimeError("cannot write " + (out / kLock).string() + ": " + std::strerror(errno));
    }
    if (!request_.resume) {
      const json marker = {{"format", kMarkerFormat}, {"kind", RunKindName(request_.kind)}};
      WriteFileAtomic(out / kMarker, marker.dump() + "\n");
    }
    fs::create_directories(out / "checkpoints");
    WriteFileAtomic(out / "config.yaml", ConfigToYaml(config));
  } catch (...) {
    Release();
    throw;
  }
}

RunFolder::~RunFolder() { Release(); }

void RunFolder::Release() {
  const fs::path& out = request_.out;
  std::error_code ec;
  if (!started_) {
    if (created_) {
      fs::remove_all(out, ec);
      created_ = false;
    } else if (!request_.resume && lock_fd_ >= 0) {
      // an empty folder taken over: take back what was put in it
      for (const char* name : {kMarker, kLock, "config.yaml"}) fs::remove(out / name, ec);
      fs::remove(out / "checkpoints", ec);
    }
    if (!aside_.empty()) {
      fs::rename(aside_, out, ec);
      if (ec) {
        spdlog::error("could not move {} back to {}: {}", aside_.string(), out.string(),
                      ec.message());
      }
      aside_.clear();
    }
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
  if (old_lock_fd_ >= 0) ::close(old_lock_fd_);
  lock_fd_ = old_lock_fd_ = -1;
}

void RunFolder::Started() {
  started_ = true;
  if (!aside_.empty()) {
    std::error_code ec;
    fs::remove_all(aside_, ec);
    if (ec)
      spdlog::warn("could not remove the replaced run folder {}: {}", aside_.string(),
                   ec.message());
    aside_.clear();
  }
  if (old_lock_fd_ >= 0) ::close(old_lock_fd_);
  old_lock_fd_ = -1;
}

MetricsPrefix ReadMetricsPrefix(const fs::path& file, const std::string& key, std::int64_t end) {
  MetricsPrefix prefix;
  std::ifstream in(file, std::ios::binary);
  if (!in) return prefix;
  std::stringstream s;
  s << in.rdbuf();
  const std::string all = s.str();
  std::size_t pos = 0;
  bool past_end = false;
  for (long number = 1; pos < all.size(); ++number) {
    const std::size_t nl = all.find('\n', pos);
    const bool final_torn = nl == std::string::npos;
    const std::string line = all.substr(pos, final_torn ? std::string::npos : nl - pos);
    pos = final_torn ? all.size() : nl + 1;
    if (line.empty()) continue;
    const json j = json::parse(line, nullptr, false);
    const bool ok = j.is_object() && j.contains(key) && j[key].is_number_integer();
    const std::string where = file.string() + ":" + std::to_string(number);
    if (!ok && final_torn) {
      spdlog::warn("{}: dropping a torn final line (a write cut short)", where);
      break;
    }
    if (!ok) {
      throw UsageError(where + ": damaged metrics line (expected a JSON object with an integer '" +
                       key + "'); repair or remove the line, then resume again");
    }
    if (past_end || j[key].get<std::int64_t>() >= end) {
      past_end = true;  // logged after the checkpoint: the resumed run logs it again
      continue;
    }
    if (j.contains("wall_seconds") && j["wall_seconds"].is_number()) {
      prefix.wall_seconds = j["wall_seconds"].get<double>();
    }
    prefix.text += line + "\n";
  }
  return prefix;
}

RunLogFile::RunLogFile(const fs::path& path)
    : sink_(std::make_shared<spdlog::sinks::basic_file_sink_mt>(path.string())) {
  spdlog::default_logger()->sinks().push_back(sink_);
}

RunLogFile::~RunLogFile() { std::erase(spdlog::default_logger()->sinks(), sink_); }

}  // namespace tdes
