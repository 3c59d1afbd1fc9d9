#include <cinechaser/simulation/DepthSensor.h>
#include <cinechaser/world/Visibility.h>
#include <mrpt/poses/CPose3D.h>

#include <algorithm>
#include <cmath>

namespace cinechaser {
namespace {

/// [-] ray parameter where the ray o + t d enters the cell's box (0 when o lies inside it).
double entryParameter(const GridGeometry& g, std::size_t idx, const mrpt::math::TPoint3D& o,
                      const mrpt::math::TPoint3D& d) {
  const int i = static_cast<int>(idx % static_cast<std::size_t>(g.nx));
  const int j = static_cast<int>((idx / static_cast<std::size_t>(g.nx)) % g.ny);
  const int k = static_cast<int>(idx / (static_cast<std::size_t>(g.nx) * g.ny));
  const double lo[3] = {g.min.x + i * g.resolution, g.min.y + j * g.resolution,
                        g.min.z + k * g.resolution};
  const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
  double t_enter = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dd[a]) < 1e-15) continue;
    const double t1 = (lo[a] - oo[a]) / dd[a], t2 = (lo[a] + g.resolution - oo[a]) / dd[a];
    t_enter = std::max(t_enter, std::min(t1, t2));
  }
  return t_enter;
}

}  // namespace

double sensorYaw(MappingOptions::Look look, const mrpt::math::TPoint3D& position,
                 const Eigen::Vector2d& velocity, double camera_yaw,
                 const std::optional<mrpt::math::TPoint3D>& forecast_end, std::size_t scan_index) {
  using Look = MappingOptions::Look;
  if (look == Look::kCamera) return camera_yaw;
  if (look == Look::kForecast && scan_index % 2 == 1 && forecast_end) {
    const double dx = forecast_end->x - position.x, dy = forecast_end->y - position.y;
    if (std::hypot(dx, dy) > 1e-9) return std::atan2(dy, dx);
  }
  if (velocity.norm() > MappingOptions::kLookTravelMinSpeed)
    return std::atan2(velocity.y(), velocity.x());
  return camera_yaw;
}

DepthSensor::DepthSensor(const OccupancyGrid& world, const MappingOptions& options)
    : world_(world), opts_(options), rng_(static_cast<unsigned>(options.seed)) {
  opts_.validate("mapping");
  for (int v = 0; v < opts_.rays_v; ++v) {
    const double el = -0.5 * opts_.vfov + (v + 0.5) * opts_.vfov / opts_.rays_v;
    for (int h = 0; h < opts_.rays_h; ++h) {
      // From the left edge (+y) to the right one, as an image row.
      const double az = 0.5 * opts_.hfov - (h + 0.5) * opts_.hfov / opts_.rays_h;
      dirs_.push_back({std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)});
    }
  }
}

DepthScan DepthSensor::scan(const SensorPose& pose) {
  DepthScan out;
  out.pose = pose;
  out.world.origin = pose.position;
  const mrpt::poses::CPose3D rot(0, 0, 0, pose.yaw, pose.pitch_down, 0);
  const GridGeometry& g = world_.geometry();
  const mrpt::math::TPoint3D& o = pose.position;
  for (const auto& ds : dirs_) {
    mrpt::math::TPoint3D d;
    rot.composePoint(ds.x, ds.y, ds.z, d.x, d.y, d.z);
    const mrpt::math::TPoint3D end = o + d * opts_.range;
    double t_hit = -1;
    for (std::size_t idx : traverseVoxels(g, o, end)) {
      if (world_.cellAtIndex(idx) != OccupancyGrid::kOccupied) continue;
      t_hit = entryParameter(g, idx, o, d) + kHitInset * g.resolution;
      break;
    }
    if (t_hit >= 0 && opts_.noise_std > 0)
      t_hit = std::max(0.0, t_hit + opts_.noise_std * noise_(rng_));
    if (t_hit < 0 || t_hit > opts_.range) {
      out.world.no_hits.push_back(end);
      continue;
    }
    out.world.hits.push_back(o + d * t_hit);
    out.sensor_hits.push_back(ds * t_hit);
  }
  return out;
}

}  // namespace cinechaser
