#include <cinechaser/io/InputFileError.h>

#include <utility>

namespace cinechaser {
namespace {

std::string composeMessage(const std::string& file, InputFileError::Where where, std::size_t index,
                           const std::string& detail) {
  std::string m = "'" + file + "'";
  if (where == InputFileError::Where::kLine) m += ", line " + std::to_string(index);
  if (where == InputFileError::Where::kEntry) m += ", entry " + std::to_string(index);
  return m + ": " + detail;
}

}  // namespace

InputFileError::InputFileError(std::string file, Where where, std::size_t index, std::string detail)
    : std::runtime_error(composeMessage(file, where, index, detail)),
      file_(std::move(file)),
      where_(where),
      index_(index),
      detail_(std::move(detail)) {}

InputFileError::InputFileError(std::string file, std::string detail)
    : InputFileError(std::move(file), Where::kFile, 0, std::move(detail)) {}

InputFileError InputFileError::atLine(std::string file, std::size_t line, std::string detail) {
  return InputFileError(std::move(file), Where::kLine, line, std::move(detail));
}

InputFileError InputFileError::atEntry(std::string file, std::size_t entry, std::string detail) {
  return InputFileError(std::move(file), Where::kEntry, entry, std::move(detail));
}

}  // namespace cinechaser
