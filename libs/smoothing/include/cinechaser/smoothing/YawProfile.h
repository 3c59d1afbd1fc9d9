#pragma once
#include <vector>

namespace cinechaser {

/// Unwrapped camera yaw r(t) [rad], linear between samples at strictly increasing times [s]
/// and held constant outside them (paper §V: the yaw heads x_c toward the target).
class YawProfile {
 public:
  YawProfile() = default;
  /// Throws std::invalid_argument unless times are finite, strictly increasing, and
  /// times.size() == yaw.size() >= 1 with finite yaw values.
  YawProfile(std::vector<double> times, std::vector<double> yaw);

  bool empty() const { return times_.empty(); }
  double startTime() const;
  double endTime() const;
  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& samples() const { return yaw_; }

  /// [rad] unwrapped yaw at t (not reduced to (-pi, pi]); clamped outside the samples.
  double yaw(double t) const;
  /// [rad/s] yaw rate at t (slope of the sample interval holding t); zero outside.
  double yawRate(double t) const;
  /// [rad/s] largest |yaw rate| over the profile.
  double maxRate() const;

 private:
  std::vector<double> times_;
  std::vector<double> yaw_;
};

}  // namespace cinechaser
