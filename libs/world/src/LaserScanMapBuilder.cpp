#include <cinechaser/io/RawlogReader.h>
#include <cinechaser/world/LaserScanMapBuilder.h>
#include <cinechaser/world/WorldMap.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3D.h>
#include <mrpt/slam/CICP.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace cinechaser {

struct LaserScanMapBuilder::Scan {
  Eigen::Vector2d origin;             ///< sensor position, map frame
  std::vector<Eigen::Vector2d> hits;  ///< valid returns within max_range, map frame
};

void LaserScanMapOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                             const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(resolution, double, c, s);
  MRPT_LOAD_CONFIG_VAR(wall_bottom, double, c, s);
  MRPT_LOAD_CONFIG_VAR(wall_top, double, c, s);
  MRPT_LOAD_CONFIG_VAR(margin, double, c, s);
  MRPT_LOAD_CONFIG_VAR(max_range, double, c, s);
  MRPT_LOAD_CONFIG_VAR(min_hits, int, c, s);
  MRPT_LOAD_CONFIG_VAR(min_hit_ratio, double, c, s);
  MRPT_LOAD_CONFIG_VAR(use_icp, bool, c, s);
  MRPT_LOAD_CONFIG_VAR(icp_threshold_distance, double, c, s);
  MRPT_LOAD_CONFIG_VAR(icp_threshold_angle, double, c, s);
  MRPT_LOAD_CONFIG_VAR(icp_max_iterations, int, c, s);
  MRPT_LOAD_CONFIG_VAR(icp_min_goodness, double, c, s);
  MRPT_LOAD_CONFIG_VAR(icp_max_correction, double, c, s);
  MRPT_LOAD_CONFIG_VAR(path_height, double, c, s);
}

void LaserScanMapOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                           const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(resolution, "[m] voxel edge of the grid");
  MRPT_SAVE_CONFIG_VAR_COMMENT(wall_bottom, "[m] walls are extruded from this height");
  MRPT_SAVE_CONFIG_VAR_COMMENT(wall_top, "[m] up to this height");
  MRPT_SAVE_CONFIG_VAR_COMMENT(margin, "[m] free border around the laser hits");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_range, "[m] returns farther than this are ignored");
  MRPT_SAVE_CONFIG_VAR_COMMENT(min_hits, "[-] returns a column needs to be a wall");
  MRPT_SAVE_CONFIG_VAR_COMMENT(min_hit_ratio, "[-] share of the beams ending in or crossing it");
  MRPT_SAVE_CONFIG_VAR_COMMENT(use_icp, "correct odometry by scan-to-map ICP");
  MRPT_SAVE_CONFIG_VAR_COMMENT(icp_threshold_distance, "[m] ICP initial pairing distance");
  MRPT_SAVE_CONFIG_VAR_COMMENT(icp_threshold_angle, "[deg] ICP initial pairing angle");
  MRPT_SAVE_CONFIG_VAR_COMMENT(icp_max_iterations, "[-] ICP iteration cap");
  MRPT_SAVE_CONFIG_VAR_COMMENT(icp_min_goodness, "[-] reject alignments pairing a smaller share");
  MRPT_SAVE_CONFIG_VAR_COMMENT(icp_max_correction, "[m] reject alignments moving the pose farther");
  MRPT_SAVE_CONFIG_VAR_COMMENT(path_height, "[m] z of the returned path points");
}

void LaserScanMapOptions::validate(const std::string& s) const {
  requireOption(std::isfinite(resolution) && resolution > 0, s, "resolution", resolution,
                "must be > 0");
  requireOption(std::isfinite(wall_bottom), s, "wall_bottom", wall_bottom, "must be finite");
  requireOption(std::isfinite(wall_top) && wall_top > wall_bottom, s, "wall_top", wall_top,
                "must be > wall_bottom");
  requireOption(std::isfinite(margin) && margin >= 0, s, "margin", margin, "must be >= 0");
  requireOption(std::isfinite(max_range) && max_range > 0 && max_range <= 1000, s, "max_range",
                max_range, "must be in (0, 1000] m");
  requireOption(min_hits >= 1, s, "min_hits", min_hits, "must be >= 1");
  requireOption(min_hit_ratio >= 0 && min_hit_ratio <= 1, s, "min_hit_ratio", min_hit_ratio,
                "must be in [0, 1]");
  requireOption(std::isfinite(icp_threshold_distance) && icp_threshold_distance > 0, s,
                "icp_threshold_distance", icp_threshold_distance, "must be > 0");
  requireOption(std::isfinite(icp_threshold_angle) && icp_threshold_angle > 0, s,
                "icp_threshold_angle", icp_threshold_angle, "must be > 0");
  requireOption(icp_max_iterations >= 1 && icp_max_iterations <= 10000, s, "icp_max_iterations",
                icp_max_iterations, "must be in [1, 10000]");
  requireOption(icp_min_goodness >= 0 && icp_min_goodness <= 1, s, "icp_min_goodness",
                icp_min_goodness, "must be in [0, 1]");
  requireOption(std::isfinite(icp_max_correction) && icp_max_correction > 0, s,
                "icp_max_correction", icp_max_correction, "must be > 0");
  requireOption(std::isfinite(path_height), s, "path_height", path_height, "must be finite");
}

LaserScanMapBuilder::LaserScanMapBuilder(const LaserScanMapOptions& options) : options_(options) {
  options_.validate("laser_map");
}
LaserScanMapBuilder::~LaserScanMapBuilder() = default;
LaserScanMapBuilder::LaserScanMapBuilder(LaserScanMapBuilder&&) noexcept = default;
LaserScanMapBuilder& LaserScanMapBuilder::operator=(LaserScanMapBuilder&&) noexcept = default;

void LaserScanMapBuilder::addOdometry(const mrpt::poses::CPose2D& increment) {
  pending_increment_ = pending_increment_ + increment;
  ++stats_.odometry_steps;
}

void LaserScanMapBuilder::addScan(const mrpt::obs::CObservation2DRangeScan& raw) {
  mrpt::obs::CObservation2DRangeScan scan = raw;
  for (std::size_t i = 0; i < scan.getScanSize(); ++i)
    if (scan.getScanRange(i) > options_.max_range) scan.setScanRangeValidity(i, false);

  const mrpt::poses::CPose2D odometry =
      odometry_poses_.empty() ? pending_increment_ : odometry_poses_.back() + pending_increment_;
  const mrpt::poses::CPose2D predicted =
      poses_.empty() ? pending_increment_ : poses_.back() + pending_increment_;
  pending_increment_ = mrpt::poses::CPose2D();
  mrpt::poses::CPose2D pose = predicted;

  if (options_.use_icp && !points_.empty()) {
    mrpt::maps::CSimplePointsMap local;
    local.insertObservation(scan);
    mrpt::slam::CICP icp;
    icp.options.thresholdDist = options_.icp_threshold_distance;
    icp.options.thresholdAng = mrpt::DEG2RAD(options_.icp_threshold_angle);
    icp.options.maxIterations = static_cast<unsigned>(options_.icp_max_iterations);
    mrpt::slam::CICP::TReturnInfo info;
    const auto pdf = icp.Align(&points_, &local, predicted, info);
    const mrpt::poses::CPose2D aligned = pdf->getMeanVal();
    const double correction = (aligned.translation() - predicted.translation()).norm();
    if (info.goodness >= options_.icp_min_goodness && correction <= options_.icp_max_correction) {
      pose = aligned;
      ++stats_.icp_accepted;
      stats_.mean_icp_correction += (correction - stats_.mean_icp_correction) / stats_.icp_accepted;
      stats_.max_icp_correction = std::max(stats_.max_icp_correction, correction);
    } else {
      ++stats_.icp_rejected;
    }
  }

  const mrpt::poses::CPose3D pose3d(pose);
  points_.insertObservation(scan, pose3d);
  auto s = std::make_unique<Scan>();
  const mrpt::poses::CPose3D sensor = pose3d + scan.sensorPose;
  s->origin = {sensor.x(), sensor.y()};
  for (std::size_t i = 0; i < scan.getScanSize(); ++i) {
    if (!scan.getScanRangeValidity(i)) continue;
    const double r = scan.getScanRange(i), a = scan.getScanAngle(i);
    const mrpt::math::TPoint3D p =
        sensor.composePoint(mrpt::math::TPoint3D(r * std::cos(a), r * std::sin(a), 0));
    s->hits.emplace_back(p.x, p.y);
  }
  scans_.push_back(std::move(s));
  poses_.push_back(pose);
  odometry_poses_.push_back(odometry);
  stamps_.push_back(scan.timestamp);
  ++stats_.scans;
}

TimedPoints LaserScanMapBuilder::path() const {
  TimedPoints out;
  for (std::size_t i = 0; i < poses_.size(); ++i)
    out.push_back({stamps_[i], {poses_[i].x(), poses_[i].y(), options_.path_height}});
  return out;
}

OccupancyGrid LaserScanMapBuilder::grid() const {
  if (scans_.empty()) throw std::logic_error("LaserScanMapBuilder::grid: no scan added");
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& s : scans_) {
    lo = lo.cwiseMin(s->origin);
    hi = hi.cwiseMax(s->origin);
    for (const auto& h : s->hits) {
      lo = lo.cwiseMin(h);
      hi = hi.cwiseMax(h);
    }
  }
  const double m = options_.margin;
  const GridGeometry g =
      GridGeometry::covering({lo.x() - m, lo.y() - m, options_.wall_bottom},
                             {hi.x() + m, hi.y() + m, options_.wall_top}, options_.resolution);
  const double res = g.resolution;
  std::vector<int> hits(static_cast<std::size_t>(g.nx) * g.ny, 0), passes(hits.size(), 0);
  auto column = [&](int i, int j) {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(g.nx) * j;
  };
  auto cellOf = [&](const Eigen::Vector2d& p) {
    return std::array<int, 2>{static_cast<int>(std::floor((p.x() - g.min.x) / res)),
                              static_cast<int>(std::floor((p.y() - g.min.y) / res))};
  };
  for (const auto& s : scans_) {
    for (const auto& h : s->hits) {
      const auto c = cellOf(h);
      ++hits[column(c[0], c[1])];
      // Free evidence: the cells the beam crosses, stopping two cells short of the return
      // (a beam grazing a wall crosses wall cells just before its own return).
      const Eigen::Vector2d d = h - s->origin;
      const double len = d.norm() - 2.0 * res;
      if (len <= 0) continue;
      const Eigen::Vector2d u = d / d.norm();
      auto cur = cellOf(s->origin);
      const auto last = cellOf(s->origin + u * len);
      int step[2];
      double t_max[2], t_delta[2];
      for (int a = 0; a < 2; ++a) {
        const double o = a == 0 ? g.min.x : g.min.y;
        step[a] = u[a] > 0 ? 1 : -1;
        const double boundary = o + (cur[a] + (u[a] > 0 ? 1 : 0)) * res;
        t_max[a] = std::abs(u[a]) > 1e-12 ? (boundary - s->origin[a]) / u[a] : 1e300;
        t_delta[a] = std::abs(u[a]) > 1e-12 ? res / std::abs(u[a]) : 1e300;
      }
      while (true) {
        ++passes[column(cur[0], cur[1])];
        if (cur == last) break;
        const int a = t_max[0] < t_max[1] ? 0 : 1;
        if (t_max[a] > len) break;
        cur[a] += step[a];
        t_max[a] += t_delta[a];
      }
    }
  }
  OccupancyGrid grid(g, OccupancyGrid::kFree);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const int h = hits[column(i, j)];
      if (h < options_.min_hits || h < options_.min_hit_ratio * (h + passes[column(i, j)]))
        continue;
      for (int k = 0; k < g.nz; ++k) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
    }
  return grid;
}

LaserScanMapBuilder LaserScanMapBuilder::fromRawlog(const std::string& path,
                                                    const LaserScanMapOptions& options) {
  RawlogReader reader(path);
  LaserScanMapBuilder builder(options);
  std::optional<mrpt::poses::CPose2D> last_odometry;
  auto handle = [&](const mrpt::obs::CObservation::Ptr& o) {
    if (auto scan = std::dynamic_pointer_cast<mrpt::obs::CObservation2DRangeScan>(o)) {
      builder.addScan(*scan);
    } else if (auto odo = std::dynamic_pointer_cast<mrpt::obs::CObservationOdometry>(o)) {
      if (last_odometry) builder.addOdometry(odo->odometry - *last_odometry);
      last_odometry = odo->odometry;
    }
  };
  RawlogReader::Entry entry;
  while (reader.next(entry)) {
    // A sensory frame with no action before it (the SENA loop starts so) is skipped, as
    // CRawlog::getActionObservationPairOrObservation skips it: the map and the path are those
    // that reader gave.
    if (entry.frame && !entry.actions) continue;
    ++builder.stats_.rawlog_entries;
    if (entry.actions) {
      if (auto move = entry.actions->getBestMovementEstimation())
        builder.addOdometry(move->poseChange->getMeanVal());
    }
    if (entry.frame)
      for (const auto& o : *entry.frame) handle(o);
    if (entry.observation) handle(entry.observation);
  }
  if (builder.stats_.scans == 0)
    throw MapLoadError("rawlog '" + path + "' holds no 2D laser scan (" +
                       std::to_string(builder.stats_.rawlog_entries) + " entries read)");
  return builder;
}

}  // namespace cinechaser
