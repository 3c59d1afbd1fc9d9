#pragma once
#include <cinechaser/core/PiecewiseLinearTrajectory.h>
#include <cinechaser/smoothing/PiecewisePolynomialTrajectory.h>
#include <cinechaser/smoothing/YawProfile.h>

#include <optional>

namespace cinechaser {

/// A rate-limited camera angle profile (yaw or gimbal pitch) and how well it follows its aim.
struct YawPlan {
  YawProfile profile;
  double max_rate = 0.0;   ///< [rad/s]
  double max_error = 0.0;  ///< [rad] largest |angle - wanted angle| at the samples
  bool rate_limited = false;
};

/// Yaw samples every `dt` over the trajectory, pointing the camera (in the horizontal plane)
/// from x_c(t) to target(t) turned right by `left` [rad] (so that the target appears `left`
/// left of the optical axis), unwrapped and limited to |r'| <= max_rate. Starts at
/// initial_yaw (or the first wanted yaw). With an empty target the yaw holds its start value.
YawPlan planYaw(const PiecewisePolynomialTrajectory& trajectory,
                const PiecewiseLinearTrajectory& target, std::optional<double> initial_yaw,
                double max_rate, double dt, double left = 0.0);

/// Gimbal pitch (down) samples every `dt`: the depression of target(t) from x_c(t) less `down`
/// [rad] (the target appears `down` below the optical axis), clamped to [lo, hi] and limited
/// to |p'| <= max_rate, starting at initial_pitch (or the first wanted pitch).
YawPlan planPitch(const PiecewisePolynomialTrajectory& trajectory,
                  const PiecewiseLinearTrajectory& target, std::optional<double> initial_pitch,
                  double lo, double hi, double max_rate, double dt, double down = 0.0);

}  // namespace cinechaser
