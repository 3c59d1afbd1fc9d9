#include <cinechaser/pipeline/ReferencePlan.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cinechaser {

ReferencePlan ReferencePlan::hover(Timestamp t0, const ChaserState& state) {
  ReferencePlan p;
  p.kind_ = Kind::kHover;
  p.t0_ = t0;
  p.initial_ = state;
  p.initial_.velocity.setZero();
  p.initial_.acceleration.setZero();
  return p;
}

ReferencePlan ReferencePlan::smooth(Timestamp t0, PiecewisePolynomialTrajectory trajectory,
                                    YawProfile yaw, YawProfile pitch) {
  if (trajectory.empty()) throw std::invalid_argument("ReferencePlan::smooth: empty trajectory");
  ReferencePlan p;
  p.kind_ = Kind::kSmooth;
  p.t0_ = t0;
  p.duration_ = trajectory.endTime();
  p.traj_ = std::move(trajectory);
  p.yaw_ = std::move(yaw);
  p.pitch_ = std::move(pitch);
  const Eigen::Vector3d end = p.traj_.derivative(p.duration_, 0);
  p.initial_.position = end;  // used after the end
  p.initial_.yaw = p.yaw_.empty() ? 0.0 : p.yaw_.yaw(p.duration_);
  p.initial_.pitch = p.pitch_.empty() ? 0.0 : p.pitch_.yaw(p.duration_);
  return p;
}

ReferencePlan ReferencePlan::brake(Timestamp t0, const ChaserState& state, double deceleration) {
  if (!(deceleration > 0))
    throw std::invalid_argument("ReferencePlan::brake: deceleration must be > 0");
  ReferencePlan p;
  p.kind_ = Kind::kBrake;
  p.t0_ = t0;
  p.initial_ = state;
  p.deceleration_ = deceleration;
  p.duration_ = state.velocity.norm() / deceleration;
  return p;
}

ChaserState ReferencePlan::stateAt(Timestamp t) const {
  const double s = std::max(0.0, secondsBetween(t0_, t));
  ChaserState out;
  switch (kind_) {
    case Kind::kHover:
      out = initial_;
      break;
    case Kind::kSmooth:
      if (s >= duration_) {
        out.position = initial_.position;
        out.yaw = initial_.yaw;
        out.pitch = initial_.pitch;
      } else {
        out.position = traj_.derivative(s, 0);
        out.velocity = traj_.derivative(s, 1);
        out.acceleration = traj_.derivative(s, 2);
        out.yaw = yaw_.empty() ? 0.0 : yaw_.yaw(s);
        out.pitch = pitch_.empty() ? 0.0 : pitch_.yaw(s);
      }
      break;
    case Kind::kBrake: {
      const double v0 = initial_.velocity.norm();
      const double tau = std::min(s, duration_);
      out.yaw = initial_.yaw;
      out.pitch = initial_.pitch;
      if (v0 <= 0) {
        out.position = initial_.position;
        break;
      }
      const Eigen::Vector3d dir = initial_.velocity / v0;
      out.position = initial_.position + dir * (v0 * tau - 0.5 * deceleration_ * tau * tau);
      if (s < duration_) {
        out.velocity = dir * (v0 - deceleration_ * tau);
        out.acceleration = -deceleration_ * dir;
      }
      break;
    }
  }
  return out;
}

double ReferencePlan::minClearance(const Esdf& esdf, Timestamp from, double dt) const {
  if (!(dt > 0)) throw std::invalid_argument("ReferencePlan::minClearance: dt must be > 0");
  const double s0 = std::max(0.0, secondsBetween(t0_, from));
  double m = std::numeric_limits<double>::infinity();
  auto eval = [&](double s) {
    const Eigen::Vector3d p = stateAt(addSeconds(t0_, s)).position;
    m = std::min(m, esdf.distance({p.x(), p.y(), p.z()}));
  };
  for (double s = s0; s < duration_; s += dt) eval(s);
  eval(std::max(s0, duration_));
  return m;
}

}  // namespace cinechaser
