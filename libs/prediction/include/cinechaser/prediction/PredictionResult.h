#pragma once
#include <cinechaser/core/PiecewiseLinearTrajectory.h>
#include <cinechaser/core/TimedPoint.h>
#include <mrpt/math/TPoint3D.h>

#include <cstddef>
#include <string>
#include <vector>

namespace cinechaser {

/// Outcome of one prediction. Statuses other than kOk/kNotConverged describe bad input;
/// the result is then a hold or the best forecast possible, as stated per value. Problems
/// that leave the forecast as computed are warnings (PredictionWarning), not statuses.
enum class PredictionStatus {
  kOk,            ///< eq. (1) solved toward g and converged
  kNotConverged,  ///< iteration or time limit hit; the best iterate is returned
  kNoViaPoints,   ///< G is empty: eq. (1) without the end constraint (obstacle-aware extrapolation)
  kFinalViaPointReached,  ///< every via-point has been passed: hold at the latest observation
  kTooFewObservations,    ///< fewer than 2 usable observations: hold at the one there is (empty if
                          ///< none)
  kEqualTimestamps,       ///< the usable observations share one timestamp: hold at the latest given
  kStationaryTarget,      ///< observed mean speed below stationary_speed: hold at the latest
                          ///< observation
  kInvalidViaPoint,     ///< g is NaN/Inf: forecast as for kNoViaPoints (a later one: the path ends
                        ///< before it)
  kViaPointOutsideMap,  ///< g lies outside the ESDF box: forecast as for kInvalidViaPoint
  kViaPointInObstacle,  ///< phi(g) < 0 and g cannot be moved out: forecast as for kInvalidViaPoint
};

/// Name of a status in lower snake case, e.g. "ok", "not_converged".
const char* toString(PredictionStatus status);

/// A problem of the input that the forecast works around (the status is unaffected).
enum class PredictionWarningCode {
  kDroppedObservations,  ///< NaN/Inf observations were dropped; forecast from the rest
  kMergedTimestamps,     ///< observations with a repeated timestamp were merged (the last one kept)
  kObservationInObstacle,  ///< a sampled observation has phi < 0: forecast computed as usual
  kViaPointMoved,          ///< phi(g) < 0: g was moved out along grad phi
};

/// Name of a warning code in lower snake case, e.g. "dropped_observations".
const char* toString(PredictionWarningCode code);

/// One warning of a prediction: its code and what was found, with the values.
struct PredictionWarning {
  PredictionWarningCode code = PredictionWarningCode::kDroppedObservations;
  std::string message;
};

/// The terms of eq. (1) (all path points, fixed via-points included).
struct PredictionCost {
  double observation = 0;  ///< 1/2 sum_n exp(gamma n) |z_n - x_p,n|^2
  double smoothness = 0;   ///< 1/2 sum_n |z_n - 2 z_n+1 + z_n+2|^2
  double obstacle = 0;     ///< 1/rho sum_n f_obs(z_n)
  double total() const { return observation + smoothness + obstacle; }
};

/// The forecast x^_p(tau) and its diagnostics.
/// Time convention: every time here is in seconds relative to the input's prediction time t
/// (reference_time); observation knots are negative, the forecast covers [0, horizon].
struct PredictionResult {
  PredictionStatus status = PredictionStatus::kOk;
  std::string message;  ///< why the status is not kOk, one clause per problem (empty for kOk)
  std::vector<PredictionWarning> warnings;  ///< problems worked around, in the order found

  Timestamp reference_time{};  ///< = input.t; tau = 0 here
  /// The path xi = z_1..z_{N_T} (eq. 1): first num_observation_points fit the observations,
  /// then future points; via-points used as fixed points are listed in fixed_points.
  std::vector<mrpt::math::TPoint3D> path;
  std::vector<double>
      knot_times;  ///< [s] t_n of each path point (eq. 7), relative to reference_time
  std::size_t num_observation_points = 0;
  std::vector<std::size_t>
      fixed_points;  ///< indices in path of the via-points (z_{N_T} = g, then later ones)
  /// x^_p over [0, horizon] (eq. 8), holding after the path's end; knots at 0, at every path
  /// knot inside (0, horizon) and at horizon.
  PiecewiseLinearTrajectory trajectory;

  TimedPoints observations_used;            ///< x_p,1..x_p,N_o sampled from the input, oldest first
  std::vector<double> observation_weights;  ///< exp(gamma n), n = 1..N_o
  double mean_speed = 0;                    ///< [m/s] v_avg of eq. 7
  double planar_height = 0;                 ///< [m] the path's height when options.planar

  std::size_t via_point_index = 0;      ///< index of g used (after advancing); feed back as input
  std::size_t via_points_advanced = 0;  ///< how many via-points were passed in this call
  std::size_t via_points_used = 0;      ///< via-points in the path (g and those after it within H)

  PredictionCost initial_cost;  ///< eq. (1) at the initial guess
  PredictionCost cost;          ///< eq. (1) at the returned path
  double min_clearance = 0;     ///< [m] min phi over the path points
  int iterations = 0;
  double solve_ms = 0;  ///< [ms] wall-clock time of the solver
  bool converged = false;

  /// True when there is a forecast to aim at (trajectory set; a hold included). False only
  /// without any usable observation (kTooFewObservations with none).
  bool usable() const { return !trajectory.empty(); }
  /// True when the forecast is a hold at one position (kFinalViaPointReached,
  /// kTooFewObservations, kEqualTimestamps, kStationaryTarget): it predicts no motion.
  bool isHold() const;
  /// True when a warning with `code` was recorded.
  bool hasWarning(PredictionWarningCode code) const;

  /// Forecast position at time `time` (clamped to [0, horizon] relative to reference_time);
  /// throws std::logic_error when trajectory is empty (no usable observation).
  mrpt::math::TPoint3D positionAt(Timestamp time) const;
};

}  // namespace cinechaser
