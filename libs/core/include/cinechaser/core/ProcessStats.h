#pragma once
// What the process has used so far, for the apps' start-up line.

namespace cinechaser {

/// [MB] peak resident memory of this process (getrusage ru_maxrss), 0 when unknown.
double peakResidentMemoryMb();

/// [s] CPU time this process has used so far, user and system, all threads (getrusage), 0 when
/// unknown.
double processCpuSeconds();

}  // namespace cinechaser
