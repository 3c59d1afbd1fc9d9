#include "YawPlanner.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace cinechaser {
namespace {

constexpr double kMinHorizontalDistance = 1e-6;  // [m] below this the bearing is undefined

double wrapToPi(double a) { return std::remainder(a, 2.0 * M_PI); }

/// Sample times every dt over [t0, t1], t1 included.
std::vector<double> sampleTimes(double t0, double t1, double dt) {
  std::vector<double> times;
  const auto steps = static_cast<std::size_t>(std::ceil((t1 - t0) / dt - 1e-9));
  for (std::size_t i = 0; i < steps; ++i) {
    const double t = t0 + static_cast<double>(i) * dt;
    if (t < t1 - 1e-6 * dt) times.push_back(t);
  }
  times.push_back(t1);
  return times;
}

/// Follows want(t) (nullopt: hold) from `initial` at most max_rate fast; `angular`: the
/// difference to the wanted value is taken modulo 2 pi (unwrapped yaw).
YawPlan rateLimited(std::vector<double> times,
                    const std::function<std::optional<double>(double)>& want,
                    std::optional<double> initial, double max_rate, bool angular) {
  YawPlan plan;
  std::vector<double> angle(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    const std::optional<double> w = want(times[i]);
    auto diff = [&](double from) { return angular ? wrapToPi(*w - from) : *w - from; };
    if (i == 0) {
      angle[0] = initial ? *initial : (w ? *w : 0.0);
    } else {
      const double wanted = w ? diff(angle[i - 1]) : 0.0;
      const double step = max_rate * (times[i] - times[i - 1]);
      const double applied = std::clamp(wanted, -step, step);
      if (applied != wanted) plan.rate_limited = true;
      angle[i] = angle[i - 1] + applied;
    }
    if (w) plan.max_error = std::max(plan.max_error, std::abs(diff(angle[i])));
  }
  plan.profile = YawProfile(std::move(times), std::move(angle));
  plan.max_rate = plan.profile.maxRate();
  return plan;
}

}  // namespace

YawPlan planYaw(const PiecewisePolynomialTrajectory& trajectory,
                const PiecewiseLinearTrajectory& target, std::optional<double> initial_yaw,
                double max_rate, double dt, double left) {
  std::optional<double> bearing_prev;
  auto want = [&](double t) -> std::optional<double> {
    if (target.empty()) return std::nullopt;
    const auto p = target.position(t);
    const Eigen::Vector3d c = trajectory.derivative(t, 0);
    const double dx = p.x - c.x(), dy = p.y - c.y();
    if (std::hypot(dx, dy) >= kMinHorizontalDistance) bearing_prev = std::atan2(dy, dx) - left;
    return bearing_prev;
  };
  return rateLimited(sampleTimes(trajectory.startTime(), trajectory.endTime(), dt), want,
                     initial_yaw, max_rate, true);
}

YawPlan planPitch(const PiecewisePolynomialTrajectory& trajectory,
                  const PiecewiseLinearTrajectory& target, std::optional<double> initial_pitch,
                  double lo, double hi, double max_rate, double dt, double down) {
  auto want = [&](double t) -> std::optional<double> {
    if (target.empty()) return std::nullopt;
    const auto p = target.position(t);
    const Eigen::Vector3d c = trajectory.derivative(t, 0);
    const double dep = std::atan2(c.z() - p.z, std::hypot(p.x - c.x(), p.y - c.y()));
    return std::clamp(dep - down, lo, hi);
  };
  return rateLimited(sampleTimes(trajectory.startTime(), trajectory.endTime(), dt), want,
                     initial_pitch, max_rate, false);
}

}  // namespace cinechaser
