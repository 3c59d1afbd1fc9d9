#pragma once
// Time conventions: the public API uses mrpt::Clock timestamps; solvers work in
// double seconds relative to a reference timestamp chosen by the caller.
#include <mrpt/core/Clock.h>

namespace cinechaser {

using Timestamp = mrpt::Clock::time_point;

/// [s] signed duration b - a.
double secondsBetween(Timestamp a, Timestamp b);

/// Timestamp `t` shifted by `seconds` (may be negative).
Timestamp addSeconds(Timestamp t, double seconds);

/// Timestamp from seconds since the UNIX epoch (as used in CSV files).
Timestamp timestampFromSeconds(double seconds_since_epoch);

}  // namespace cinechaser
