#pragma once
#include <cinechaser/core/Time.h>
#include <cinechaser/pipeline/ReferencePlan.h>
#include <mrpt/math/TTwist3D.h>
#include <mrpt/poses/CPose3D.h>

namespace cinechaser {

/// The interface between a real or simulated drone and ChaseNavigator (the 3D counterpart
/// of mrpt::nav::CRobot2NavInterface). The user implements it for their vehicle. Every
/// method returns false on failure; the navigator then enters ERROR and calls emergencyStop().
class ChaseVehicle {
 public:
  virtual ~ChaseVehicle() = default;

  /// The current pose (world frame; yaw = camera heading), twist (world frame: linear [m/s],
  /// angular [rad/s]) and the time they were measured.
  virtual bool getCurrentPoseAndTwist(mrpt::poses::CPose3D& pose, mrpt::math::TTwist3D& twist,
                                      Timestamp& stamp) = 0;
  /// Command mode "trajectory": from now on follow `plan` (position, velocity, acceleration
  /// and yaw at any time; it holds its final state after its end). Default: unsupported.
  virtual bool sendReference(const ReferencePlan& plan) {
    (void)plan;
    return false;
  }
  /// Command mode "setpoint": track `setpoint`, the reference state at time `t`. Default:
  /// unsupported.
  virtual bool sendSetpoint(const ChaserState& setpoint, Timestamp t) {
    (void)setpoint;
    (void)t;
    return false;
  }
  /// Normal stop (cancel, suspend, end of the chase): follow `braking`, a constant-deceleration
  /// stop along the current reference, then hover where it ends.
  virtual bool stop(const ReferencePlan& braking) = 0;
  /// Emergency stop (an error): stop by the vehicle's own means, now.
  virtual bool emergencyStop() = 0;
  /// The navigation clock: wall-clock time for a real vehicle, simulated time in a simulator.
  virtual Timestamp navigationTime() { return mrpt::Clock::now(); }
};

}  // namespace cinechaser
