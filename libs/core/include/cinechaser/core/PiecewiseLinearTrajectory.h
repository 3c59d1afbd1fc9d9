#pragma once
#include <cinechaser/core/TimedPoint.h>
#include <mrpt/math/TPoint3D.h>

#include <vector>

namespace cinechaser {

/// Positions at strictly increasing times [s, relative to a caller-chosen reference],
/// linearly interpolated between knots (paper eq. 8) and held constant outside them.
class PiecewiseLinearTrajectory {
 public:
  PiecewiseLinearTrajectory() = default;
  /// Throws std::invalid_argument unless times are finite and strictly increasing and
  /// times.size() == points.size() >= 1.
  PiecewiseLinearTrajectory(std::vector<double> times, std::vector<mrpt::math::TPoint3D> points);

  /// The observed path of `points` (time order, strictly increasing stamps), in seconds from
  /// the first one. A single point becomes a target standing still for 1 s. Throws
  /// std::invalid_argument for no point or stamps that do not increase.
  static PiecewiseLinearTrajectory fromTimedPoints(const TimedPoints& points);

  bool empty() const { return times_.empty(); }
  std::size_t size() const { return times_.size(); }
  double startTime() const;
  double endTime() const;
  const std::vector<double>& times() const { return times_; }
  const std::vector<mrpt::math::TPoint3D>& points() const { return points_; }

  /// Position at time t; clamps to the first/last knot outside [startTime, endTime].
  mrpt::math::TPoint3D position(double t) const;
  /// [m/s] velocity at t (one-sided at knots: the piece starting at t); zero outside.
  mrpt::math::TPoint3D velocity(double t) const;
  /// [m] total polyline length.
  double length() const;

 private:
  std::vector<double> times_;
  std::vector<mrpt::math::TPoint3D> points_;
};

}  // namespace cinechaser
