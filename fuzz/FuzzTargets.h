#pragma once
// The fuzz targets: each feeds one input file to one loader and returns 0. A loader may
// reject the input only with its documented error (a std::runtime_error: ConfigError,
// InputFileError, MapLoadError); anything else (a crash, a sanitizer report, another exception
// type, a hang) is a finding. Each target is built twice: as a libFuzzer binary
// (scripts/fuzz, clang -fsanitize=fuzzer,address) and into the test that replays the corpus
// and the regressions (tests/apps/fuzz_corpus_test.cpp, with CINECHASER_FUZZ_REPLAY).
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

namespace cinechaser::fuzz {

/// A fresh private folder for the targets' temporary files (created once per process).
const std::string& scratchDir();
/// Prints why an input was rejected when CINECHASER_FUZZ_VERBOSE is set (corpus triage).
void noteRejected(const char* target, const std::exception& e);
/// Writes `data` to `<scratchDir()>/<name>` and returns the path.
std::string writeScratch(const std::string& name, const std::uint8_t* data, std::size_t size);

int iniLoader(const std::uint8_t* data, std::size_t size);      ///< loadLayeredIni + loadScenario
int octomapLoader(const std::uint8_t* data, std::size_t size);  ///< WorldMap::loadOctoMap (.bt)
int rawlogReader(const std::uint8_t* data, std::size_t size);   ///< RawlogReader over every entry
int csvReader(const std::uint8_t* data, std::size_t size);      ///< readTrajectoryCsv

}  // namespace cinechaser::fuzz

/// Defines the libFuzzer entry point for one target (not in the corpus-replay test).
#ifdef CINECHASER_FUZZ_REPLAY
#define CINECHASER_FUZZ_ENTRY(fn)
#else
#define CINECHASER_FUZZ_ENTRY(fn)                                                     \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    return cinechaser::fuzz::fn(data, size);                                          \
  }
#endif
