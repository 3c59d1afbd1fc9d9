#include <cinechaser/core/Time.h>

#include <chrono>
#include <cmath>

namespace cinechaser {

double secondsBetween(Timestamp a, Timestamp b) {
  return std::chrono::duration<double>(b - a).count();
}

Timestamp addSeconds(Timestamp t, double seconds) {
  return t +
         std::chrono::duration_cast<mrpt::Clock::duration>(std::chrono::duration<double>(seconds));
}

Timestamp timestampFromSeconds(double seconds_since_epoch) {
  return mrpt::Clock::fromDouble(seconds_since_epoch);
}

}  // namespace cinechaser
