#pragma once
#include <cinechaser/core/PiecewiseLinearTrajectory.h>
#include <cinechaser/smoothing/PiecewisePolynomialTrajectory.h>
#include <cinechaser/smoothing/YawProfile.h>

#include <optional>

namespace cinechaser {

struct YawPlan {
  YawProfile profile;
  double max_rate = 0.0;   ///< [rad/s]
  double max_error = 0.0;  ///< [rad] largest |yaw - bearing| at the samples
  bool rate_limited = false;
};

/// Yaw samples every `dt` over the trajectory, pointing the camera (in the horizontal plane)
/// from x_c(t) to target(t), unwrapped and limited to |r'| <= max_rate. Starts at
/// initial_yaw (or the first bearing). With an empty target the yaw holds its start value.
YawPlan planYaw(const PiecewisePolynomialTrajectory& trajectory,
                const PiecewiseLinearTrajectory& target, std::optional<double> initial_yaw,
                double max_rate, double dt);

}  // namespace cinechaser
