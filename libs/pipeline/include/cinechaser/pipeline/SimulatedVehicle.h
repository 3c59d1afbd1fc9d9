#pragma once
#include <cinechaser/pipeline/ChaseVehicle.h>

namespace cinechaser {

/// How a SimulatedVehicle follows its commanded reference.
enum class TrackingModel {
  kExact,        ///< it is where the reference says, with the reference's velocity
  kSecondOrder,  ///< PD tracking of the reference's position and velocity, with its acceleration
                 ///< fed forward
};

/// A ChaseVehicle that follows the reference it was sent, for the simulator, rawlog playback,
/// tests and examples. The navigation clock is set with setTime(); track() moves the vehicle
/// along its reference to a time, and the pose it reports is the one of its last track().
class SimulatedVehicle : public ChaseVehicle {
 public:
  /// Starts at rest (hovering) in `start` at time `t0`. `frequency` [rad/s] and `damping` [-]
  /// are the second-order model's natural frequency and damping ratio.
  SimulatedVehicle(Timestamp t0, const ChaserState& start,
                   TrackingModel model = TrackingModel::kExact, double frequency = 3.0,
                   double damping = 0.9);

  /// Sets the navigation clock.
  void setTime(Timestamp now) { now_ = now; }
  /// Moves the vehicle to time `t` along its reference; `dt` [s] is the step the second-order
  /// model integrates over (semi-implicit Euler). The first call after construction, and any
  /// call with the exact model, puts the vehicle on the reference.
  void track(Timestamp t, double dt);
  /// The vehicle's state at its last track() (the reference's acceleration, exact model).
  const ChaserState& state() const { return state_; }
  Timestamp stamp() const { return stamp_; }
  const ReferencePlan& plan() const { return plan_; }

  bool getCurrentPoseAndTwist(mrpt::poses::CPose3D& pose, mrpt::math::TTwist3D& twist,
                              Timestamp& t) override;
  bool sendReference(const ReferencePlan& plan) override;
  bool stop(const ReferencePlan& braking) override;
  /// Hovers where the reference is at the navigation time.
  bool emergencyStop() override;
  Timestamp navigationTime() override { return now_; }

 private:
  TrackingModel model_;
  double frequency_, damping_;
  Timestamp now_, stamp_;
  ChaserState state_;
  ReferencePlan plan_;
  bool tracked_ = false;
};

}  // namespace cinechaser
