#pragma once
// What the process (or the calling thread) has used so far: the apps' start-up line, and the
// one-core cost of a control cycle.

namespace cinechaser {

/// [MB] peak resident memory of this process (getrusage ru_maxrss), 0 when unknown.
double peakResidentMemoryMb();

/// [s] CPU time this process has used so far, user and system, all threads (getrusage), 0 when
/// unknown.
double processCpuSeconds();

/// [s] CPU time the calling thread has used so far (CLOCK_THREAD_CPUTIME_ID): a cost on one core
/// that other processes' load does not inflate; 0 when unknown.
double threadCpuSeconds();

}  // namespace cinechaser
