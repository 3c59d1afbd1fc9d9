#pragma once
#include <cinechaser/core/Time.h>
#include <mrpt/math/TPoint3D.h>

#include <vector>

namespace cinechaser {

/// A timestamped 3D position (a target observation, a sample of a path).
struct TimedPoint {
  Timestamp stamp{};
  mrpt::math::TPoint3D position{0, 0, 0};
};

using TimedPoints = std::vector<TimedPoint>;

/// True when every coordinate is finite.
bool isFinite(const mrpt::math::TPoint3D& p);

}  // namespace cinechaser
