#include <cinechaser/simulation/ScriptedTarget.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

PiecewiseLinearTrajectory scriptedTargetTrajectory(const ScriptedTargetSpec& spec) {
  const auto& w = spec.waypoints;
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("scripted target: " + what);
  };
  if (w.size() < 2) fail("needs at least 2 waypoints, got " + std::to_string(w.size()));
  if (!(spec.speed > 0) || !std::isfinite(spec.speed)) fail("speed must be > 0");
  if (!spec.speed_factors.empty() && spec.speed_factors.size() != w.size() - 1)
    fail("speed_factors needs one value per segment (" + std::to_string(w.size() - 1) + "), got " +
         std::to_string(spec.speed_factors.size()));
  if (!spec.pauses.empty() && spec.pauses.size() != w.size())
    fail("pauses needs one value per waypoint (" + std::to_string(w.size()) + "), got " +
         std::to_string(spec.pauses.size()));
  std::vector<double> times;
  std::vector<mrpt::math::TPoint3D> pts;
  double t = 0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (!(std::isfinite(w[i].x) && std::isfinite(w[i].y) && std::isfinite(w[i].z)))
      fail("waypoint " + std::to_string(i) + " is not finite");
    if (i > 0) {
      const double f = spec.speed_factors.empty() ? 1.0 : spec.speed_factors[i - 1];
      if (!(f > 0) || !std::isfinite(f))
        fail("speed_factors[" + std::to_string(i - 1) + "] must be > 0");
      const double len = (w[i] - w[i - 1]).norm();
      if (len <= 0)
        fail("waypoints " + std::to_string(i - 1) + " and " + std::to_string(i) + " coincide");
      t += len / (spec.speed * f);
    }
    times.push_back(t);
    pts.push_back(w[i]);
    const double p = spec.pauses.empty() ? 0.0 : spec.pauses[i];
    if (p < 0 || !std::isfinite(p)) fail("pauses[" + std::to_string(i) + "] must be >= 0");
    if (p > 0) {
      t += p;
      times.push_back(t);
      pts.push_back(w[i]);
    }
  }
  return PiecewiseLinearTrajectory(std::move(times), std::move(pts));
}

}  // namespace cinechaser
