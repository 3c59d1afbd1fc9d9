#include <cinechaser/core/ProcessStats.h>
#include <sys/resource.h>

namespace cinechaser {

double peakResidentMemoryMb() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return usage.ru_maxrss / 1024.0;  // Linux: kilobytes
}

}  // namespace cinechaser
