#include <cinechaser/pipeline/SimulatedVehicle.h>

namespace cinechaser {

SimulatedVehicle::SimulatedVehicle(Timestamp t0, const ChaserState& start, TrackingModel model,
                                   double frequency, double damping)
    : model_(model),
      frequency_(frequency),
      damping_(damping),
      now_(t0),
      stamp_(t0),
      state_(start),
      plan_(ReferencePlan::hover(t0, start)) {}

void SimulatedVehicle::track(Timestamp t, double dt) {
  const ChaserState ref = plan_.stateAt(t);
  if (model_ == TrackingModel::kExact || !tracked_) {
    state_.position = ref.position;
    state_.velocity = ref.velocity;
    state_.acceleration = ref.acceleration;
  } else {
    const double wn = frequency_, zeta = damping_;
    const Eigen::Vector3d a = ref.acceleration + wn * wn * (ref.position - state_.position) +
                              2 * zeta * wn * (ref.velocity - state_.velocity);
    state_.acceleration = a;
    state_.velocity += a * dt;
    state_.position += state_.velocity * dt;
  }
  state_.yaw = ref.yaw;
  state_.pitch = ref.pitch;
  stamp_ = t;
  tracked_ = true;
}

bool SimulatedVehicle::getCurrentPoseAndTwist(mrpt::poses::CPose3D& pose,
                                              mrpt::math::TTwist3D& twist, Timestamp& t) {
  const auto& p = state_.position;
  const auto& v = state_.velocity;
  pose = mrpt::poses::CPose3D(p.x(), p.y(), p.z(), state_.yaw, 0, 0);
  twist = mrpt::math::TTwist3D(v.x(), v.y(), v.z(), 0, 0, 0);
  t = stamp_;
  return true;
}

bool SimulatedVehicle::sendReference(const ReferencePlan& plan) {
  plan_ = plan;
  return true;
}

bool SimulatedVehicle::stop(const ReferencePlan& braking) {
  plan_ = braking;
  return true;
}

bool SimulatedVehicle::emergencyStop() {
  plan_ = ReferencePlan::hover(now_, plan_.stateAt(now_));
  return true;
}

}  // namespace cinechaser
