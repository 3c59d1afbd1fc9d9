#pragma once
// The error every reader of an input file throws: it names the file, where in it
// (a line of a text file or an entry of a rawlog) and what is wrong.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace cinechaser {

/// Bad or unreadable input file. what() = "<file>[, line N | , entry N]: <detail>".
class InputFileError : public std::runtime_error {
 public:
  enum class Where { kFile, kLine, kEntry };

  /// A problem with the file as a whole (missing, empty, no data rows...).
  InputFileError(std::string file, std::string detail);
  /// A problem at a 1-based line of a text file.
  static InputFileError atLine(std::string file, std::size_t line, std::string detail);
  /// A problem at a 0-based entry (serialized object) of a rawlog.
  static InputFileError atEntry(std::string file, std::size_t entry, std::string detail);

  const std::string& file() const { return file_; }
  Where where() const { return where_; }
  /// The line (1-based) or entry (0-based) number; 0 when where() == kFile.
  std::size_t index() const { return index_; }
  const std::string& detail() const { return detail_; }

 private:
  InputFileError(std::string file, Where where, std::size_t index, std::string detail);
  std::string file_;
  Where where_ = Where::kFile;
  std::size_t index_ = 0;
  std::string detail_;
};

}  // namespace cinechaser
