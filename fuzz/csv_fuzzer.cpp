// Fuzz target: the CSV trajectory reader (t,x,y,z with a header row).
#include <cinechaser/io/TrajectoryFiles.h>

#include "FuzzTargets.h"

namespace cinechaser::fuzz {

int csvReader(const std::uint8_t* data, std::size_t size) {
  const std::string path = writeScratch("trajectory.csv", data, size);
  try {
    const TimedPoints pts = readTrajectoryCsv(path);
    // The reader's contract: at least one point, finite, strictly increasing stamps.
    if (pts.empty()) throw std::logic_error("csv: no points and no error");
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!isFinite(pts[i].position)) throw std::logic_error("csv: non-finite point returned");
      if (i && !(pts[i].stamp > pts[i - 1].stamp))
        throw std::logic_error("csv: stamps not increasing");
    }
  } catch (const InputFileError& e) {
    noteRejected("csv", e);
  }
  return 0;
}

}  // namespace cinechaser::fuzz

CINECHASER_FUZZ_ENTRY(csvReader)
