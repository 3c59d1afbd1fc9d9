#pragma once
// Options of the rawlog playback: what to replay, where the target observations,
// the robot's path and the map come from. Sections [playback], [playback.target],
// [playback.robot], [playback.map], [playback.octomap]; doc/playback.md has the tables.
#include <cinechaser/core/Options.h>
#include <cinechaser/simulation/ChaseHarness.h>

#include <cmath>
#include <string>

namespace cinechaser {

/// The replay itself, INI section [playback].
struct PlaybackOptions : public StageOptions {
  HarnessOptions harness;   ///< dt (between observations), plan_sample_dt, chaser_start,
                            ///< start_distance, start_elevation, progress
  std::string name = "";    ///< run name (empty: the INI file's stem)
  std::string rawlog = "";  ///< input rawlog (either format); relative to the INI's folder; may be
                            ///< empty for [playback.target] source = planned
  double duration =
      0.0;  ///< [s] replay at most this long from the first target observation (0: all of it)
  double tail = 1.0;                ///< [s] keep chasing this long after the last observation
  std::string via_points = "auto";  ///< "auto": placed along the observed target path
                                    ///< ([via_points]); else "x y z; ..." [m]
  bool evaluate_prediction = true;  ///< ADE/FDE of the predictor vs constant velocity over the
                                    ///< observed path ([prediction_eval])

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// Where the target observations come from, INI section [playback.target].
struct PlaybackTargetOptions : public StageOptions {
  enum class Source {
    kRobotPose,     ///< robot_pose: CObservationRobotPose
    kBearingRange,  ///< bearing_range: CObservationBearingRange + the robot's pose
    kRobot,         ///< robot: the recorded robot's path ([playback.robot])
    kPlanned,       ///< planned: a path planned through the map's free floor slice
  };
  Source source = Source::kRobot;  ///< INI: robot_pose | bearing_range | robot | planned
  std::string sensor_label =
      "";  ///< robot_pose / bearing_range: sensor label of the observations (empty: any label)
  int landmark_id = -1;  ///< bearing_range: landmark ID of the target (-1: the first measurement of
                         ///< each observation)
  double z_offset =
      0.0;  ///< [m] added to the z of every observation (e.g. a planar robot path at z = 0)
  double min_period = 0.0;  ///< [s] keep at most one observation per this period (0: all)
  std::string waypoints =
      "";  ///< planned: "x y z; ..." [m] visited in order; z is the height of the floor slice
  double speed = 0.5;             ///< [m/s] planned: target speed along the path
  double observation_rate = 5.0;  ///< [Hz] planned: observations per second
  double clearance =
      0.3;  ///< [m] planned: minimum distance of the path from occupied cells of the slice
  double start_time = 1.0e9;  ///< [s since epoch] planned: timestamp of the first observation

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// The recorded robot's path (the target itself, the bearing sensor's carrier, the 3D scans'
/// carrier), INI section [playback.robot].
struct PlaybackRobotOptions : public StageOptions {
  enum class Path {
    kOdometry,     ///< odometry: integrated
    kScanMatched,  ///< scan_matched: odometry corrected by ICP on the 2D scans ([laser_map])
    kFile,         ///< file: read from `file`
  };
  enum class Odometry {
    kAuto,          ///< auto: actions if the rawlog has any, else observations
    kActions,       ///< actions: CActionRobotMovement2D
    kObservations,  ///< observations: CObservationOdometry
  };
  Path path = Path::kOdometry;          ///< INI: odometry | scan_matched | file
  Odometry odometry = Odometry::kAuto;  ///< INI: auto | actions | observations
  std::string file = "";  ///< path = file: CPose3DInterpolator text ("t x y z yaw pitch roll") or
                          ///< CSV "t,x,y,z" (.csv); relative to the INI's folder

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// Where the map comes from, INI section [playback.map].
struct PlaybackMapOptions : public StageOptions {
  enum class Source {
    kWorld,       ///< world: [world] + [world.collision] + [world.visibility]
    kLaserScans,  ///< laser_scans: 2D scans along the robot path extruded into walls ([laser_map])
    kScans3d,     ///< scans_3d: 3D scans inserted into an OctoMap ([playback.octomap]), then
                  ///< [world.collision] / [world.visibility]
  };
  Source source = Source::kWorld;  ///< INI: world | laser_scans | scans_3d

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// The OctoMap built from 3D scans, INI section [playback.octomap].
struct PlaybackOctoMapOptions : public StageOptions {
  double resolution = 0.1;        ///< [m] leaf size of the OctoMap
  double max_range = 10.0;        ///< [m] returns farther than this only clear space up to it
  std::string sensor_label = "";  ///< insert only the scans with this label (empty: every 3D scan)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

const char* toString(PlaybackTargetOptions::Source source);
const char* toString(PlaybackRobotOptions::Path path);
const char* toString(PlaybackRobotOptions::Odometry odometry);
const char* toString(PlaybackMapOptions::Source source);

}  // namespace cinechaser
