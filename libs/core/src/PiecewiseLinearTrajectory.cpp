#include <cinechaser/core/PiecewiseLinearTrajectory.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

PiecewiseLinearTrajectory::PiecewiseLinearTrajectory(std::vector<double> times,
                                                     std::vector<mrpt::math::TPoint3D> points)
    : times_(std::move(times)), points_(std::move(points)) {
  if (times_.size() != points_.size() || times_.empty()) {
    std::ostringstream os;
    os << "PiecewiseLinearTrajectory: need as many times as points (>=1), got " << times_.size()
       << " times and " << points_.size() << " points";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t i = 0; i < times_.size(); ++i) {
    if (!std::isfinite(times_[i]) || (i > 0 && !(times_[i] > times_[i - 1]))) {
      std::ostringstream os;
      os << "PiecewiseLinearTrajectory: times must be finite and strictly increasing; t[" << i
         << "]=" << times_[i];
      throw std::invalid_argument(os.str());
    }
  }
}

PiecewiseLinearTrajectory PiecewiseLinearTrajectory::fromTimedPoints(const TimedPoints& pts) {
  if (pts.empty())
    throw std::invalid_argument("PiecewiseLinearTrajectory::fromTimedPoints: no point");
  std::vector<double> times;
  std::vector<mrpt::math::TPoint3D> points;
  for (const auto& p : pts) {
    times.push_back(secondsBetween(pts.front().stamp, p.stamp));
    points.push_back(p.position);
  }
  if (times.size() == 1) {  // a single point: a stationary target
    times.push_back(1.0);
    points.push_back(points.front());
  }
  return PiecewiseLinearTrajectory(std::move(times), std::move(points));
}

double PiecewiseLinearTrajectory::startTime() const {
  if (empty()) throw std::logic_error("PiecewiseLinearTrajectory: empty");
  return times_.front();
}

double PiecewiseLinearTrajectory::endTime() const {
  if (empty()) throw std::logic_error("PiecewiseLinearTrajectory: empty");
  return times_.back();
}

mrpt::math::TPoint3D PiecewiseLinearTrajectory::position(double t) const {
  if (empty()) throw std::logic_error("PiecewiseLinearTrajectory: empty");
  if (t <= times_.front()) return points_.front();
  if (t >= times_.back()) return points_.back();
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - times_.begin()) - 1;
  const double s = (t - times_[i]) / (times_[i + 1] - times_[i]);
  return points_[i] + (points_[i + 1] - points_[i]) * s;
}

mrpt::math::TPoint3D PiecewiseLinearTrajectory::velocity(double t) const {
  if (empty()) throw std::logic_error("PiecewiseLinearTrajectory: empty");
  if (t < times_.front() || t >= times_.back()) return {0, 0, 0};
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - times_.begin()) - 1;
  return (points_[i + 1] - points_[i]) * (1.0 / (times_[i + 1] - times_[i]));
}

double PiecewiseLinearTrajectory::length() const {
  double L = 0;
  for (std::size_t i = 1; i < points_.size(); ++i) L += (points_[i] - points_[i - 1]).norm();
  return L;
}

}  // namespace cinechaser
