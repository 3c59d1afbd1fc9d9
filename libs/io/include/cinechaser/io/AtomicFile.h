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

/// Why `name` cannot name a folder directly inside an output folder ("" when it can): it must be
/// non-empty, at most 200 bytes, not start with '.' (so not "." or ".."), and contain no '/',
/// '\\' or control character.
std::string runNameProblem(const std::string& name);

/// Checks that `out_dir` can be created (if missing) and a file created in it, and leaves the
/// file system as it was; throws std::runtime_error naming the folder and the OS error otherwise.
void requireWritableFolder(const std::string& out_dir);

/// Removes what dead processes left in `out_dir`: `*.tmp-<pid>` files and folders, and
/// `<name>.old-<pid>` folders (renamed back to `<name>` when `<name>` is missing, i.e. a
/// replace was interrupted between its two renames). Entries of live processes are kept.
void cleanStaleTemporaries(const std::string& out_dir);

/// Builds the folder `<out_dir>/<name>/` all or nothing: `write` fills
/// `<out_dir>/<name>.tmp-<pid>/` (its argument). When complete, a previous `<name>/` is renamed to
/// `<name>.old-<pid>/`, the new folder renamed in, and only then the old one deleted, so at every
/// moment a complete copy exists (cleanStaleTemporaries, called first, recovers it after a crash).
/// If `write` throws, the temporary folder is removed and the exception passes on. Throws
/// std::invalid_argument when runNameProblem(name) is not empty or the final folder would not be
/// directly inside `out_dir`. Returns the final folder.
std::string writeFolderAtomically(const std::string& out_dir, const std::string& name,
                                  const std::function<void(const std::string& dir)>& write);

}  // namespace cinechaser
