#pragma once
#include <cinechaser/smoothing/PiecewisePolynomialTrajectory.h>
#include <cinechaser/smoothing/YawProfile.h>

#include <limits>
#include <string>

namespace cinechaser {

/// Outcome of smooth(). The first four carry a usable trajectory (see usable()).
enum class SmootherStatus {
  kOptimal,              ///< QP optimum, certified by its KKT conditions; limits met
  kOptimalTimeRescaled,  ///< optimum after stretching the knot times by time_scale to meet limits
  kLimitsExceeded,       ///< optimum, but speed/acceleration bounds exceed the limits (reported)
  kApproximate,          ///< equalities and corridor hold, but optimality was not certified
  kNotConverged,         ///< the solver could not meet the equalities; no trajectory
  kInfeasible,           ///< no Bezier curve of this degree fits (e.g. initial state leaves box 1)
  kInvalidKnots,         ///< knots not strictly increasing
  kNonFiniteInput,       ///< NaN or infinite value in the input
  kDegenerateBox,        ///< box with a half-extent <= 0 or non-orthonormal axes
  kInitialStateOutsideCorridor,  ///< x0 is not inside the first box
};

/// Name of a status in lower snake case, e.g. "optimal", "not_converged".
const char* toString(SmootherStatus status);

struct SmootherResult {
  SmootherStatus status = SmootherStatus::kNotConverged;
  std::string message;                       ///< human-readable detail of the status
  PiecewisePolynomialTrajectory trajectory;  ///< x_c(t), world frame; empty unless usable()
  YawProfile yaw;                            ///< r(t); empty unless usable()
  YawProfile pitch;  ///< gimbal pitch (down) p(t); empty unless usable() with a gimbal camera

  double objective =
      std::numeric_limits<double>::quiet_NaN();  ///< jerk_integral + lambda*waypoint_error
  double jerk_integral = std::numeric_limits<double>::quiet_NaN();  ///< [m^2/s^5] integral |x'''|^2
  double waypoint_error = std::numeric_limits<double>::quiet_NaN();  ///< [m^2] sum |x(t_k)-v_k|^2
  double equality_residual =
      std::numeric_limits<double>::quiet_NaN();  ///< max |initial-state / knot-jump| residual [m,
                                                 ///< m/s, ...]
  double containment_margin =
      std::numeric_limits<double>::quiet_NaN();  ///< [m] min over control points of distance to the
                                                 ///< box faces (>= 0: inside)
  double max_speed = std::numeric_limits<double>::quiet_NaN();  ///< [m/s] hodograph bound of |x'|
  double max_acceleration =
      std::numeric_limits<double>::quiet_NaN();  ///< [m/s^2] hodograph bound of |x''|
  double time_scale = 1.0;     ///< [-] stretch applied to the knot times (1: none)
  int active_constraints = 0;  ///< control-point coordinates on a box face
  bool certified = false;      ///< KKT conditions verified at the returned solution
  double kkt_stationarity =
      std::numeric_limits<double>::quiet_NaN();  ///< reduced-gradient max norm
  int ceres_iterations = 0;                      ///< trust-region iterations over all Ceres solves
  int outer_iterations = 0;                      ///< active-set changes + AL outer iterations
  bool used_fallback = false;     ///< the active-set iteration fell back to the AL loop
  double solve_ms = 0.0;          ///< [ms] wall time of smooth()
  double yaw_max_rate = 0.0;      ///< [rad/s] largest |r'| of the profile
  double yaw_max_error = 0.0;     ///< [rad] largest |r - bearing to target| at samples
  bool yaw_rate_limited = false;  ///< the rate limit changed the yaw somewhere
  double pitch_max_rate = 0.0;    ///< [rad/s] largest |p'| of the gimbal profile
  double pitch_max_error = 0.0;   ///< [rad] largest |p - wanted pitch| at samples

  /// True when trajectory and yaw are set (Optimal, OptimalTimeRescaled, LimitsExceeded,
  /// Approximate).
  bool usable() const {
    return status == SmootherStatus::kOptimal || status == SmootherStatus::kOptimalTimeRescaled ||
           status == SmootherStatus::kLimitsExceeded || status == SmootherStatus::kApproximate;
  }
};

}  // namespace cinechaser
