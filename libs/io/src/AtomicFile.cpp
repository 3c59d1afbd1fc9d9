#include <cinechaser/io/AtomicFile.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>
#include <vector>

namespace cinechaser {
namespace {

std::runtime_error osError(const std::string& what, const std::string& file) {
  return std::runtime_error(what + " '" + file + "': " + std::strerror(errno));
}

std::string parentFolder(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) throw std::invalid_argument("AtomicFile: empty output path");
  temp_ = path_ + ".tmp-" + std::to_string(static_cast<long>(::getpid()));
}

AtomicFile::~AtomicFile() {
  if (!committed_) ::unlink(temp_.c_str());
}

void AtomicFile::commit() {
  if (committed_) throw std::logic_error("AtomicFile: '" + path_ + "' already committed");
  const int fd = ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw osError("cannot open temporary output", temp_);
  if (::fsync(fd) != 0) {
    const auto err = osError("cannot fsync temporary output", temp_);
    ::close(fd);
    throw err;
  }
  ::close(fd);
  if (::rename(temp_.c_str(), path_.c_str()) != 0)
    throw osError("cannot rename '" + temp_ + "' onto", path_);
  committed_ = true;
  // Make the rename itself durable; failing here cannot un-commit, so it is best effort.
  const int dir = ::open(parentFolder(path_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

void writeFileAtomic(const std::string& path, const std::string& bytes) {
  AtomicFile file(path);
  const int fd = ::open(file.tempPath().c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw osError("cannot create output", file.tempPath());
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const auto err = osError("cannot write output", file.tempPath());
      ::close(fd);
      throw err;
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) throw osError("cannot close output", file.tempPath());
  file.commit();
}

std::string runNameProblem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.size() > 200) return "must be at most 200 bytes long";
  if (name[0] == '.') return "must not start with '.' (no '.', '..' or hidden folders)";
  for (const char c : name) {
    if (c == '/' || c == '\\') return "must not contain '/' or '\\' (it names one folder)";
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return "must not contain control characters";
  }
  return {};
}

void requireWritableFolder(const std::string& out_dir) {
  namespace fs = std::filesystem;
  // The outermost folder this check creates, removed again: a run refused later leaves nothing.
  fs::path created;
  std::error_code ec;
  for (fs::path p = fs::absolute(out_dir).lexically_normal(); !p.empty() && !fs::exists(p, ec);
       p = p.parent_path()) {
    created = p;
    if (p == p.parent_path()) break;
  }
  fs::create_directories(out_dir, ec);
  if (ec)
    throw std::runtime_error("cannot create output folder '" + out_dir + "': " + ec.message());
  const std::string probe =
      (fs::path(out_dir) / (".write-probe.tmp-" + std::to_string(::getpid()))).string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err = errno;
  if (fd >= 0) {
    ::close(fd);
    ::unlink(probe.c_str());
  }
  if (!created.empty()) fs::remove_all(created, ec);
  if (fd < 0) {
    errno = err;
    throw osError("output folder is not writable: cannot create", probe);
  }
}

namespace {

// The pid in "<stem>.<tag>-<pid>", or 0 when `file` does not end so.
long taggedPid(const std::string& file, const std::string& tag, std::string* stem) {
  const auto at = file.rfind("." + tag + "-");
  if (at == std::string::npos || at == 0) return 0;
  const std::string digits = file.substr(at + tag.size() + 2);
  if (digits.empty() || digits.size() > 9) return 0;
  for (const char c : digits)
    if (c < '0' || c > '9') return 0;
  if (stem) *stem = file.substr(0, at);
  return std::stol(digits);
}

bool processIsDead(long pid) { return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH; }

}  // namespace

void cleanStaleTemporaries(const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<fs::path> entries;
  for (fs::directory_iterator it(out_dir, ec), end; !ec && it != end; it.increment(ec))
    entries.push_back(it->path());
  for (const auto& p : entries) {
    const std::string file = p.filename().string();
    std::string stem;
    if (const long pid = taggedPid(file, "tmp", nullptr); pid > 0 && processIsDead(pid)) {
      fs::remove_all(p, ec);
    } else if (const long old_pid = taggedPid(file, "old", &stem);
               old_pid > 0 && processIsDead(old_pid)) {
      const fs::path original = p.parent_path() / stem;
      if (!fs::exists(fs::symlink_status(original, ec)))
        fs::rename(p, original, ec);
      else
        fs::remove_all(p, ec);
    }
  }
}

std::string writeFolderAtomically(const std::string& out_dir, const std::string& name,
                                  const std::function<void(const std::string& dir)>& write) {
  namespace fs = std::filesystem;
  if (const std::string problem = runNameProblem(name); !problem.empty())
    throw std::invalid_argument("run folder name '" + name + "' " + problem);
  fs::create_directories(out_dir);
  fs::path base = fs::absolute(out_dir).lexically_normal();
  if (base.filename().empty()) base = base.parent_path();  // "out/" -> "out"
  const fs::path final_dir = (base / name).lexically_normal();
  if (final_dir.parent_path() != base)
    throw std::invalid_argument("run folder '" + final_dir.string() + "' is not directly inside '" +
                                base.string() + "'");
  cleanStaleTemporaries(base.string());
  const std::string pid = std::to_string(::getpid());
  const fs::path tmp_dir = base / (name + ".tmp-" + pid);
  const fs::path old_dir = base / (name + ".old-" + pid);
  fs::remove_all(tmp_dir);
  fs::create_directories(tmp_dir);
  try {
    write(tmp_dir.string());
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp_dir, ec);
    throw;
  }
  std::error_code ec;
  const bool had_old = fs::exists(fs::symlink_status(final_dir, ec));
  if (had_old) {
    fs::remove_all(old_dir);
    try {
      fs::rename(final_dir, old_dir);
    } catch (...) {
      fs::remove_all(tmp_dir, ec);
      throw;
    }
  }
  try {
    fs::rename(tmp_dir, final_dir);
  } catch (...) {
    if (had_old) fs::rename(old_dir, final_dir, ec);  // put the previous run back
    fs::remove_all(tmp_dir, ec);
    throw;
  }
  if (had_old) fs::remove_all(old_dir, ec);
  return (fs::path(out_dir) / name).string();
}

}  // namespace cinechaser
