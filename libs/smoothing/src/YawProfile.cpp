#include <cinechaser/smoothing/YawProfile.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

YawProfile::YawProfile(std::vector<double> times, std::vector<double> yaw)
    : times_(std::move(times)), yaw_(std::move(yaw)) {
  std::ostringstream os;
  if (times_.empty() || times_.size() != yaw_.size()) {
    os << "YawProfile: need as many times as yaw samples (>=1), got " << times_.size()
       << " times and " << yaw_.size() << " samples";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t i = 0; i < times_.size(); ++i) {
    if (!std::isfinite(times_[i]) || !std::isfinite(yaw_[i]) ||
        (i > 0 && !(times_[i] > times_[i - 1]))) {
      os << "YawProfile: times must be finite and strictly increasing and yaw finite; t[" << i
         << "]=" << times_[i] << " yaw=" << yaw_[i];
      throw std::invalid_argument(os.str());
    }
  }
}

double YawProfile::startTime() const {
  if (empty()) throw std::logic_error("YawProfile: empty");
  return times_.front();
}

double YawProfile::endTime() const {
  if (empty()) throw std::logic_error("YawProfile: empty");
  return times_.back();
}

double YawProfile::yaw(double t) const {
  if (empty()) throw std::logic_error("YawProfile: empty");
  if (t <= times_.front()) return yaw_.front();
  if (t >= times_.back()) return yaw_.back();
  const auto i =
      static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) -
      1;
  const double s = (t - times_[i]) / (times_[i + 1] - times_[i]);
  return yaw_[i] + s * (yaw_[i + 1] - yaw_[i]);
}

double YawProfile::yawRate(double t) const {
  if (empty()) throw std::logic_error("YawProfile: empty");
  if (t < times_.front() || t >= times_.back()) return 0.0;
  const auto i =
      static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) -
      1;
  return (yaw_[i + 1] - yaw_[i]) / (times_[i + 1] - times_[i]);
}

double YawProfile::maxRate() const {
  double m = 0.0;
  for (std::size_t i = 1; i < times_.size(); ++i)
    m = std::max(m, std::abs(yaw_[i] - yaw_[i - 1]) / (times_[i] - times_[i - 1]));
  return m;
}

}  // namespace cinechaser
