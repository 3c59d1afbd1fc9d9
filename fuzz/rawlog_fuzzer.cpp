// Fuzz target: the rawlog reader (plain or gzip, observations or actions/sensory frames).
#include <cinechaser/io/InputFileError.h>
#include <cinechaser/io/RawlogReader.h>

#include "FuzzTargets.h"

namespace cinechaser::fuzz {

int rawlogReader(const std::uint8_t* data, std::size_t size) {
  const std::string path = writeScratch("input.rawlog", data, size);
  try {
    RawlogReader reader(path);
    RawlogReader::Entry e;
    std::size_t n = 0;
    while (reader.next(e)) {
      if (!e.observation && !e.frame)
        throw std::logic_error("rawlog: an entry with neither observation nor frame");
      if (++n > 100000) break;
    }
  } catch (const InputFileError& e) {
    noteRejected("rawlog", e);
  }
  return 0;
}

}  // namespace cinechaser::fuzz

CINECHASER_FUZZ_ENTRY(rawlogReader)
