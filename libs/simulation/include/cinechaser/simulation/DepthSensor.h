#pragma once
// The drone's simulated depth sensor: a grid of rays cast against the true world's occupancy.
#include <cinechaser/world/MappingOptions.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <cinechaser/world/OnlineMap.h>

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <random>
#include <vector>

namespace cinechaser {

/// The sensor's pose: position, yaw (about +z from +x) and pitch down (positive: the optical
/// axis below the horizon), as mrpt::poses::CPose3D(x, y, z, yaw, pitch_down, 0).
struct SensorPose {
  mrpt::math::TPoint3D position{0, 0, 0};  ///< [m]
  double yaw = 0;                          ///< [rad]
  double pitch_down = 0;                   ///< [rad]
};

/// The sensor's yaw, the exploration bias of `look` (doc/mapping.md, "The sensor"): camera:
/// `camera_yaw`; travel: the heading of the drone's horizontal `velocity` while it is faster
/// than MappingOptions::kLookTravelMinSpeed, else `camera_yaw`; forecast: the scans of odd
/// `scan_index` look from `position` towards `forecast_end` (the target's forecast at the end of
/// its horizon; the space the target is heading into), the others (and all while there is no
/// forecast, or it ends above the drone) as travel.
double sensorYaw(MappingOptions::Look look, const mrpt::math::TPoint3D& position,
                 const Eigen::Vector2d& velocity, double camera_yaw,
                 const std::optional<mrpt::math::TPoint3D>& forecast_end, std::size_t scan_index);

/// One scan: the world-frame rays for the map and the returns in the sensor frame (x forward,
/// y left, z up) for the rawlog.
struct DepthScan {
  SensorPose pose;
  RangeScan world;                                ///< hits and no-return rays, world frame
  std::vector<mrpt::math::TPoint3D> sensor_hits;  ///< [m] the hits in the sensor frame
};

/// Casts options.rays_h x options.rays_v rays, evenly spread over the field of view (ray
/// centres at (a + 1/2) / rays of each angle range), up to options.range. A ray returns at the
/// first occupied cell of `world` it crosses (the project's voxel traversal): at the point where
/// it enters that cell, moved kHitInset of a cell inside it; with noise_std > 0 the range gets
/// Gaussian noise (fixed seed) and a noisy range beyond options.range is no return. Free and
/// unknown cells let the ray through; so does all outside the grid.
class DepthSensor {
 public:
  /// [-] share of a cell's edge the return lies inside the hit cell.
  static constexpr double kHitInset = 1e-3;

  /// `world` must outlive the sensor. Throws ConfigError when options fail validate().
  DepthSensor(const OccupancyGrid& world, const MappingOptions& options);
  DepthScan scan(const SensorPose& pose);

  /// The unit ray directions in the sensor frame, in scan order (elevation-major).
  const std::vector<mrpt::math::TPoint3D>& directions() const { return dirs_; }

 private:
  const OccupancyGrid& world_;
  MappingOptions opts_;
  std::vector<mrpt::math::TPoint3D> dirs_;
  std::mt19937 rng_;
  std::normal_distribution<double> noise_{0.0, 1.0};
};

}  // namespace cinechaser
