#pragma once
// A 3D wall map and the robot's path from a ground robot's 2D laser scans and odometry
// (e.g. the rawlogs in MRPT's datasets), for evaluating prediction on real motion and for
// rawlog playback.
#include <cinechaser/core/Options.h>
#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/poses/CPose2D.h>

#include <memory>
#include <string>
#include <vector>

namespace mrpt::obs {
class CObservation2DRangeScan;
}

namespace cinechaser {

/// Options of LaserScanMapBuilder (INI section [laser_map]).
struct LaserScanMapOptions : public StageOptions {
  double resolution = 0.1;   ///< [m] voxel edge of the grid
  double wall_bottom = 0.0;  ///< [m] walls are extruded from this height...
  double wall_top = 2.0;     ///< [m] ...up to this height (the grid spans exactly this)
  double margin = 1.0;       ///< [m] free border added around the laser hits
  double max_range = 30.0;   ///< [m] returns farther than this are ignored
  int min_hits = 2;  ///< [-] a column is a wall when at least this many returns end in it...
  double min_hit_ratio =
      0.2;  ///< [-] ...and they are at least this share of the beams that end in or cross it
  bool use_icp = true;                   ///< correct odometry by scan-to-map ICP (mrpt::slam::CICP)
  double icp_threshold_distance = 0.75;  ///< [m] ICP's initial pairing distance
  double icp_threshold_angle = 15.0;     ///< [deg] ICP's initial pairing angle
  int icp_max_iterations = 80;           ///< [-] ICP iteration cap
  double icp_min_goodness =
      0.4;  ///< [-] an alignment pairing fewer points than this share is rejected (odometry kept)
  double icp_max_correction =
      1.0;  ///< [m] an alignment moving the pose farther than this from odometry is rejected
  double path_height = 0.5;  ///< [m] z of the path points returned by path()

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// What the builder read and did.
struct LaserScanMapStats {
  std::size_t rawlog_entries = 0;  ///< entries read from the rawlog (0 when fed by hand)
  std::size_t scans = 0;           ///< 2D scans used
  std::size_t odometry_steps = 0;  ///< odometry increments applied
  std::size_t icp_accepted = 0;
  std::size_t icp_rejected = 0;
  double mean_icp_correction =
      0;  ///< [m] mean |ICP pose - odometry-predicted pose| over accepted alignments
  double max_icp_correction = 0;  ///< [m]
};

/// Incremental builder: feed it odometry increments and scans in time order. The pose of a
/// scan is the previous scan's pose composed with the odometry increment since then,
/// refined (when use_icp) by aligning the scan with the points of all earlier scans.
/// grid() marks a voxel column occupied when enough returns end in it (min_hits,
/// min_hit_ratio against the beams crossing it) and extrudes it over [wall_bottom, wall_top].
class LaserScanMapBuilder {
 public:
  explicit LaserScanMapBuilder(const LaserScanMapOptions& options = {});
  ~LaserScanMapBuilder();
  LaserScanMapBuilder(LaserScanMapBuilder&&) noexcept;
  LaserScanMapBuilder& operator=(LaserScanMapBuilder&&) noexcept;

  /// Reads every 2D scan and the odometry of a rawlog (actions/sensory-frames or
  /// observations format; CActionRobotMovement2D or CObservationOdometry) with RawlogReader,
  /// skipping a sensory frame that has no action before it (as CRawlog does).
  /// Throws InputFileError when the file is missing, empty, truncated or corrupt (naming the
  /// entry where it broke), MapLoadError when it holds no 2D scan. Prints nothing.
  static LaserScanMapBuilder fromRawlog(const std::string& path,
                                        const LaserScanMapOptions& options = {});

  /// Odometry motion since the previous call (accumulated until the next scan).
  void addOdometry(const mrpt::poses::CPose2D& increment);
  /// A scan taken at scan.timestamp after the odometry added so far.
  void addScan(const mrpt::obs::CObservation2DRangeScan& scan);

  const LaserScanMapOptions& options() const { return options_; }
  const LaserScanMapStats& stats() const { return stats_; }
  /// Robot poses at each scan: corrected (ICP) and odometry only.
  const std::vector<mrpt::poses::CPose2D>& poses() const { return poses_; }
  const std::vector<mrpt::poses::CPose2D>& odometryPoses() const { return odometry_poses_; }
  const std::vector<Timestamp>& stamps() const { return stamps_; }
  /// The robot's path at each scan: (x, y, path_height) of poses().
  TimedPoints path() const;
  /// All laser returns in the map frame (at the sensor's height).
  const mrpt::maps::CSimplePointsMap& points() const { return points_; }
  /// The extruded wall grid; throws std::logic_error when no scan was added.
  OccupancyGrid grid() const;

 private:
  struct Scan;
  LaserScanMapOptions options_;
  LaserScanMapStats stats_;
  mrpt::poses::CPose2D pending_increment_;
  std::vector<mrpt::poses::CPose2D> poses_, odometry_poses_;
  std::vector<Timestamp> stamps_;
  std::vector<std::unique_ptr<Scan>> scans_;  ///< sensor origin and returns in the map frame
  mrpt::maps::CSimplePointsMap points_;
};

}  // namespace cinechaser
