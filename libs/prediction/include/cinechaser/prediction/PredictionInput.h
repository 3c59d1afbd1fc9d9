#pragma once
#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/world/Esdf.h>
#include <mrpt/math/TPoint3D.h>

#include <cstddef>
#include <vector>

namespace cinechaser {

/// Data of one prediction (paper §III).
struct PredictionInput {
  /// Observed target positions x_p, any order, any number (the predictor sorts them and
  /// samples N_o of them `observation_spacing` apart, ending with the latest).
  TimedPoints observations;
  /// Via-points G = g_1..g_M, passed in order.
  std::vector<mrpt::math::TPoint3D> via_points;
  /// Index in via_points of the current via-point g (via_points.size(): all passed).
  std::size_t via_point_index = 0;
  /// The distance field phi of the prior map (must outlive the call; required).
  const Esdf* esdf = nullptr;
  /// Prediction time t; the forecast covers (t, t + horizon].
  Timestamp t{};
};

}  // namespace cinechaser
