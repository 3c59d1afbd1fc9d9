#include <cinechaser/io/AtomicFile.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <utility>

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

std::string writeFolderAtomically(const std::string& out_dir, const std::string& name,
                                  const std::function<void(const std::string& dir)>& write) {
  std::filesystem::create_directories(out_dir);
  const std::filesystem::path final_dir = std::filesystem::path(out_dir) / name;
  const std::filesystem::path tmp_dir =
      std::filesystem::path(out_dir) / (name + ".tmp-" + std::to_string(::getpid()));
  std::filesystem::remove_all(tmp_dir);
  std::filesystem::create_directories(tmp_dir);
  try {
    write(tmp_dir.string());
    std::filesystem::remove_all(final_dir);
    std::filesystem::rename(tmp_dir, final_dir);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove_all(tmp_dir, ec);
    throw;
  }
  return final_dir.string();
}

}  // namespace cinechaser
