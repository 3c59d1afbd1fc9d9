#pragma once
#include <cinechaser/core/CameraModel.h>
#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/core/PiecewiseLinearTrajectory.h>
#include <mrpt/math/TPoint3D.h>

#include <optional>
#include <vector>

namespace cinechaser {

/// Data of one smoothing problem (paper §V, eq. (9)). Times are double seconds in one time
/// base (the pipeline uses seconds relative to t_0); the target trajectory uses the same base.
struct SmootherInput {
  mrpt::math::TPoint3D x0{0, 0, 0};              ///< [m] chaser position at t_0
  mrpt::math::TPoint3D v0{0, 0, 0};              ///< [m/s] chaser velocity at t_0
  mrpt::math::TPoint3D a0{0, 0, 0};              ///< [m/s^2] chaser acceleration at t_0
  std::vector<double> knots;                     ///< [s] t_0 < t_1 < ... < t_N
  std::vector<mrpt::math::TPoint3D> viewpoints;  ///< [m] v_1..v_N, aimed at x(t_k)
  std::vector<OrientedBox> boxes;     ///< corridor box k holds x(t) for t in [t_{k-1}, t_k]
  PiecewiseLinearTrajectory target;   ///< predicted target x_p(t) for the yaw (may be empty)
  std::optional<double> initial_yaw;  ///< [rad] current camera yaw; if unset, the bearing at t_0
  /// Camera: the yaw holds the target at its desired image point, and with a gimbal a pitch
  /// profile is planned; nullptr: the yaw heads at the target, no pitch profile.
  const CameraOptions* camera = nullptr;
  std::optional<double> initial_pitch;  ///< [rad] current gimbal pitch; unset: the wanted one

  /// Number of pieces N (= boxes.size()).
  std::size_t numPieces() const { return boxes.size(); }
};

}  // namespace cinechaser
