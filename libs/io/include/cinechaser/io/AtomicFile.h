#pragma once
// All-or-nothing output files: data goes to "<path>.tmp-<pid>" in the same folder, which is
// fsync'ed and renamed onto <path> only when complete. A reader (or a crash, SIGINT, an
// exception) therefore sees either the complete new file, the previous file, or nothing.
#include <functional>
#include <string>

namespace cinechaser {

/// One pending output file. Write to tempPath() with any stream, then commit(); if the
/// object is destroyed before commit() (an exception unwinding), the temporary is removed.
class AtomicFile {
 public:
  /// Throws std::invalid_argument for an empty path. Creates nothing yet.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::string& path() const { return path_; }
  /// "<path>.tmp-<pid>": the name to write to.
  const std::string& tempPath() const { return temp_; }
  /// fsync(temp), rename(temp -> path), fsync(folder). Throws std::runtime_error (with the
  /// OS error text) if the temporary is missing or a system call fails; the temporary is then
  /// removed by the destructor. Calling it twice throws std::logic_error.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::string path_;
  std::string temp_;
  bool committed_ = false;
};

/// Writes `bytes` to `path` atomically (see AtomicFile). Throws std::runtime_error on failure
/// (for example a missing folder or a full disk), leaving any previous file untouched.
void writeFileAtomic(const std::string& path, const std::string& bytes);

/// Builds the folder `<out_dir>/<name>/` all or nothing: `write` fills
/// `<out_dir>/<name>.tmp-<pid>/` (its argument), which then replaces any previous `<name>/`. If
/// `write` throws, the temporary folder is removed and the exception passes on. Returns the final
/// folder.
std::string writeFolderAtomically(const std::string& out_dir, const std::string& name,
                                  const std::function<void(const std::string& dir)>& write);

}  // namespace cinechaser
