#pragma once
// Files the tests write and read back: one scratch folder per test process (ctest runs the
// tests of one executable in parallel processes).
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

namespace cinechaser::test {

/// <system temp dir>/<name>_<pid>, created when missing.
inline std::filesystem::path scratchDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

/// The whole file as bytes (empty when it cannot be read).
inline std::string readBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

/// Writes `bytes` to <dir>/<name> and returns that path.
inline std::string writeBytes(const std::filesystem::path& dir, const std::string& name,
                              const std::string& bytes) {
  const std::string p = (dir / name).string();
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

}  // namespace cinechaser::test
