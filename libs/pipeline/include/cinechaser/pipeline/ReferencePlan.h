#pragma once
#include <cinechaser/core/Time.h>
#include <cinechaser/smoothing/PiecewisePolynomialTrajectory.h>
#include <cinechaser/smoothing/YawProfile.h>
#include <cinechaser/world/Esdf.h>
#include <Eigen/Core>

namespace cinechaser {

/// Kinematic state of the chaser's reference.
struct ChaserState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      ///< [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  ///< [m/s^2]
  double yaw = 0;                                          ///< [rad]
  double pitch = 0;  ///< [rad] camera pitch down (a gimbal's; CameraOptions::pitchOf)
};

/// The reference the chaser follows: a smoothed plan, a braking manoeuvre, or a hover.
/// After its end it holds the final position at rest.
class ReferencePlan {
 public:
  enum class Kind { kHover, kSmooth, kBrake };

  ReferencePlan() = default;
  /// Hover at `state.position` from `t0` on.
  static ReferencePlan hover(Timestamp t0, const ChaserState& state);
  /// The smoother's trajectory, whose time 0 is `t0`; `pitch`: the gimbal's (empty: 0).
  static ReferencePlan smooth(Timestamp t0, PiecewisePolynomialTrajectory trajectory,
                              YawProfile yaw, YawProfile pitch = {});
  /// Constant deceleration `deceleration` [m/s^2] along -velocity until rest (C1 at t0).
  static ReferencePlan brake(Timestamp t0, const ChaserState& state, double deceleration);

  Kind kind() const { return kind_; }
  Timestamp start() const { return t0_; }
  /// [s] duration from start to rest (0 for a hover).
  double duration() const { return duration_; }
  ChaserState stateAt(Timestamp t) const;
  /// Min of phi over the plan from `from` to its end, sampled every `dt` [s] (plus the end).
  double minClearance(const Esdf& esdf, Timestamp from, double dt) const;
  const PiecewisePolynomialTrajectory& trajectory() const { return traj_; }

 private:
  Kind kind_ = Kind::kHover;
  Timestamp t0_{};
  double duration_ = 0;
  ChaserState initial_;
  double deceleration_ = 0;
  PiecewisePolynomialTrajectory traj_;
  YawProfile yaw_;
  YawProfile pitch_;
};

}  // namespace cinechaser
