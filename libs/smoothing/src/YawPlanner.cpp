#include "YawPlanner.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace cinechaser {
namespace {

constexpr double kMinHorizontalDistance = 1e-6;  // [m] below this the bearing is undefined

double wrapToPi(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

YawPlan planYaw(const PiecewisePolynomialTrajectory& trajectory,
                const PiecewiseLinearTrajectory& target, std::optional<double> initial_yaw,
                double max_rate, double dt) {
  const double t0 = trajectory.startTime(), t1 = trajectory.endTime();
  std::vector<double> times;
  const auto steps = static_cast<std::size_t>(std::ceil((t1 - t0) / dt - 1e-9));
  for (std::size_t i = 0; i < steps; ++i) {
    const double t = t0 + static_cast<double>(i) * dt;
    if (t < t1 - 1e-6 * dt) times.push_back(t);
  }
  times.push_back(t1);

  YawPlan plan;
  std::vector<double> yaw(times.size());
  std::optional<double> bearing_prev;
  auto bearing = [&](double t) -> std::optional<double> {
    if (target.empty()) return std::nullopt;
    const auto p = target.position(t);
    const Eigen::Vector3d c = trajectory.derivative(t, 0);
    const double dx = p.x - c.x(), dy = p.y - c.y();
    if (std::hypot(dx, dy) < kMinHorizontalDistance) return bearing_prev;
    return std::atan2(dy, dx);
  };
  for (std::size_t i = 0; i < times.size(); ++i) {
    const std::optional<double> b = bearing(times[i]);
    if (b) bearing_prev = b;
    if (i == 0) {
      yaw[0] = initial_yaw ? *initial_yaw : (b ? *b : 0.0);
    } else {
      const double want = b ? wrapToPi(*b - yaw[i - 1]) : 0.0;
      const double step = max_rate * (times[i] - times[i - 1]);
      const double applied = std::clamp(want, -step, step);
      if (applied != want) plan.rate_limited = true;
      yaw[i] = yaw[i - 1] + applied;
    }
    if (b) plan.max_error = std::max(plan.max_error, std::abs(wrapToPi(*b - yaw[i])));
  }
  plan.profile = YawProfile(std::move(times), std::move(yaw));
  plan.max_rate = plan.profile.maxRate();
  return plan;
}

}  // namespace cinechaser
