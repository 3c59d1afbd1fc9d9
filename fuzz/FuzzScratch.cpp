#include "FuzzTargets.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace cinechaser::fuzz {

const std::string& scratchDir() {
  // Removed with its files when the process exits normally.
  struct Scratch {
    std::string dir;
    Scratch() {
      const char* tmp = std::getenv("TMPDIR");
      dir = std::string(tmp && *tmp ? tmp : "/tmp") + "/cinechaser_fuzz_XXXXXX";
      if (!::mkdtemp(dir.data()))
        throw std::logic_error("fuzz: cannot create a scratch folder in " + dir);
    }
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const Scratch scratch;
  return scratch.dir;
}

void noteRejected(const char* target, const std::exception& e) {
  if (std::getenv("CINECHASER_FUZZ_VERBOSE"))
    std::fprintf(stderr, "[%s] rejected: %s\n", target, e.what());
}

std::string writeScratch(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratchDir() + "/" + name;
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!f) throw std::logic_error("fuzz: cannot write " + path);
  return path;
}

}  // namespace cinechaser::fuzz
