#pragma once
#include <cinechaser/core/PiecewiseLinearTrajectory.h>

#include <vector>

namespace cinechaser {

/// A scripted target: a polyline through waypoints driven at a speed profile, with
/// optional pauses (e.g. hiding behind a building). Via-points (known to the drone) are a
/// subset of the waypoints.
struct ScriptedTargetSpec {
  std::vector<mrpt::math::TPoint3D> waypoints;  ///< [m] polyline, first = start
  double speed = 0.5;                           ///< [m/s] nominal speed
  std::vector<double> speed_factors;            ///< per segment multiplier of speed (empty: all 1)
  std::vector<double> pauses;                   ///< [s] wait at each waypoint (empty: none)
};

/// The true target motion as a trajectory in seconds from t = 0. Throws
/// std::invalid_argument with the offending index for < 2 waypoints, a non-positive or
/// non-finite speed/factor, negative pauses, or mismatched list sizes.
PiecewiseLinearTrajectory scriptedTargetTrajectory(const ScriptedTargetSpec& spec);

}  // namespace cinechaser
