#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/simulation/PlaybackOptions.h>

#include <cmath>

namespace cinechaser {
namespace {

using TargetSource = PlaybackTargetOptions::Source;
const ChoiceNames<TargetSource> kTargetSourceNames = {
    {TargetSource::kRobotPose, "robot_pose"},
    {TargetSource::kBearingRange, "bearing_range"},
    {TargetSource::kRobot, "robot"},
    {TargetSource::kPlanned, "planned"}};
using RobotPath = PlaybackRobotOptions::Path;
const ChoiceNames<RobotPath> kRobotPathNames = {{RobotPath::kOdometry, "odometry"},
                                                {RobotPath::kScanMatched, "scan_matched"},
                                                {RobotPath::kFile, "file"}};
using Odometry = PlaybackRobotOptions::Odometry;
const ChoiceNames<Odometry> kOdometryNames = {{Odometry::kAuto, "auto"},
                                              {Odometry::kActions, "actions"},
                                              {Odometry::kObservations, "observations"}};
using MapSource = PlaybackMapOptions::Source;
const ChoiceNames<MapSource> kMapSourceNames = {{MapSource::kWorld, "world"},
                                                {MapSource::kLaserScans, "laser_scans"},
                                                {MapSource::kScans3d, "scans_3d"}};

}  // namespace

const char* toString(PlaybackTargetOptions::Source v) { return choiceName(v, kTargetSourceNames); }
const char* toString(PlaybackRobotOptions::Path v) { return choiceName(v, kRobotPathNames); }
const char* toString(PlaybackRobotOptions::Odometry v) { return choiceName(v, kOdometryNames); }
const char* toString(PlaybackMapOptions::Source v) { return choiceName(v, kMapSourceNames); }

void PlaybackOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                         const std::string& s) {
  harness.load(c, s);
  name = c.read_string(s, "name", name);
  rawlog = c.read_string(s, "rawlog", rawlog);
  MRPT_LOAD_CONFIG_VAR(duration, double, c, s);
  MRPT_LOAD_CONFIG_VAR(tail, double, c, s);
  via_points = c.read_string(s, "via_points", via_points);
  MRPT_LOAD_CONFIG_VAR(evaluate_prediction, bool, c, s);
}

void PlaybackOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                       const std::string& s) const {
  harness.save(c, s);
  MRPT_SAVE_CONFIG_VAR_COMMENT(name, "run name (empty: the INI file's stem)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(rawlog,
                               "input rawlog (either format), relative to the INI's folder");
  MRPT_SAVE_CONFIG_VAR_COMMENT(duration,
                               "[s] replay at most this long from the first observation (0: all)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(tail, "[s] keep chasing this long after the last observation");
  MRPT_SAVE_CONFIG_VAR_COMMENT(via_points,
                               "auto (along the observed path, [via_points]) | x y z; x y z; ...");
  MRPT_SAVE_CONFIG_VAR_COMMENT(evaluate_prediction,
                               "ADE/FDE vs constant velocity ([prediction_eval])");
}

void PlaybackOptions::validate(const std::string& s) const {
  harness.validate(s);
  if (!name.empty())
    requireOption(runNameProblem(name).empty(), s, "name", name, runNameProblem(name));
  requireOption(duration >= 0 && std::isfinite(duration), s, "duration", duration, "must be >= 0");
  requireOption(tail >= 0 && std::isfinite(tail), s, "tail", tail, "must be >= 0");
  if (via_points != "auto") {
    requireOption(!parsePointList(via_points, s, "via_points").empty(), s, "via_points", via_points,
                  "must be auto or at least one point");
  }
}

void PlaybackTargetOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                               const std::string& s) {
  loadChoice(c, s, "source", source, kTargetSourceNames);
  sensor_label = c.read_string(s, "sensor_label", sensor_label);
  MRPT_LOAD_CONFIG_VAR(landmark_id, int, c, s);
  MRPT_LOAD_CONFIG_VAR(z_offset, double, c, s);
  MRPT_LOAD_CONFIG_VAR(min_period, double, c, s);
  waypoints = c.read_string(s, "waypoints", waypoints);
  MRPT_LOAD_CONFIG_VAR(speed, double, c, s);
  MRPT_LOAD_CONFIG_VAR(observation_rate, double, c, s);
  MRPT_LOAD_CONFIG_VAR(clearance, double, c, s);
  MRPT_LOAD_CONFIG_VAR(start_time, double, c, s);
}

void PlaybackTargetOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                             const std::string& s) const {
  saveChoice(c, s, "source", source, kTargetSourceNames,
             "robot_pose | bearing_range | robot | planned");
  MRPT_SAVE_CONFIG_VAR_COMMENT(sensor_label,
                               "robot_pose / bearing_range: sensor label (empty: any)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(landmark_id,
                               "bearing_range: target landmark ID (-1: first measurement)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(z_offset, "[m] added to the z of every observation");
  MRPT_SAVE_CONFIG_VAR_COMMENT(min_period, "[s] at most one observation per this period (0: all)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(waypoints,
                               "planned: x y z; ... visited in order (z: floor slice height)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(speed, "[m/s] planned: target speed");
  MRPT_SAVE_CONFIG_VAR_COMMENT(observation_rate, "[Hz] planned: observations per second");
  MRPT_SAVE_CONFIG_VAR_COMMENT(clearance,
                               "[m] planned: min distance from occupied cells of the slice");
  MRPT_SAVE_CONFIG_VAR_COMMENT(start_time,
                               "[s since epoch] planned: stamp of the first observation");
}

void PlaybackTargetOptions::validate(const std::string& s) const {
  requireOption(landmark_id >= -1, s, "landmark_id", landmark_id, "must be >= -1");
  requireOption(std::isfinite(z_offset), s, "z_offset", z_offset, "must be finite");
  requireOption(min_period >= 0 && std::isfinite(min_period), s, "min_period", min_period,
                "must be >= 0");
  requireOption(speed > 0 && std::isfinite(speed), s, "speed", speed, "must be > 0");
  requireOption(observation_rate > 0 && observation_rate <= 1000, s, "observation_rate",
                observation_rate, "must be in (0, 1000] Hz");
  requireOption(clearance >= 0 && std::isfinite(clearance), s, "clearance", clearance,
                "must be >= 0");
  requireOption(std::isfinite(start_time), s, "start_time", start_time, "must be finite");
  if (source == Source::kPlanned) {
    requireOption(parsePointList(waypoints, s, "waypoints").size() >= 2, s, "waypoints", waypoints,
                  "source = planned needs at least two waypoints");
  }
}

void PlaybackRobotOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                              const std::string& s) {
  loadChoice(c, s, "path", path, kRobotPathNames);
  loadChoice(c, s, "odometry", odometry, kOdometryNames);
  file = c.read_string(s, "file", file);
}

void PlaybackRobotOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                            const std::string& s) const {
  saveChoice(c, s, "path", path, kRobotPathNames,
             "odometry | scan_matched ([laser_map] ICP) | file");
  saveChoice(c, s, "odometry", odometry, kOdometryNames,
             "auto | actions (CActionRobotMovement2D) | observations (CObservationOdometry)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(file, "path = file: CPose3DInterpolator text or CSV t,x,y,z");
}

void PlaybackRobotOptions::validate(const std::string& s) const {
  requireOption(path != Path::kFile || !file.empty(), s, "file", file, "path = file needs a file");
}

void PlaybackMapOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                            const std::string& s) {
  loadChoice(c, s, "source", source, kMapSourceNames);
}

void PlaybackMapOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                          const std::string& s) const {
  saveChoice(c, s, "source", source, kMapSourceNames,
             "world | laser_scans ([laser_map]) | scans_3d ([playback.octomap])");
}

// Every key of the section is a choice, which loadChoice has already checked.
void PlaybackMapOptions::validate(const std::string& /*section*/) const {}

void PlaybackOctoMapOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                                const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(resolution, double, c, s);
  MRPT_LOAD_CONFIG_VAR(max_range, double, c, s);
  sensor_label = c.read_string(s, "sensor_label", sensor_label);
}

void PlaybackOctoMapOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                              const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(resolution, "[m] OctoMap leaf size");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_range, "[m] returns farther than this only clear space");
  MRPT_SAVE_CONFIG_VAR_COMMENT(sensor_label,
                               "insert only scans with this label (empty: all 3D scans)");
}

void PlaybackOctoMapOptions::validate(const std::string& s) const {
  requireOption(resolution > 0.005 && resolution <= 2, s, "resolution", resolution,
                "must be in (0.005, 2] m");
  requireOption(max_range > 0 && max_range <= 1000, s, "max_range", max_range,
                "must be in (0, 1000] m");
}

}  // namespace cinechaser
