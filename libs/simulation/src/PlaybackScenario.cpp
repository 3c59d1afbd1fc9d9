#include "MappingSection.h"

#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/io/InputFileError.h>
#include <cinechaser/io/RawlogReader.h>
#include <cinechaser/io/TrajectoryFiles.h>
#include <cinechaser/simulation/PlaybackFloorPath.h>
#include <cinechaser/simulation/PlaybackScenario.h>
#include <cinechaser/simulation/ScenarioChecks.h>
#include <cinechaser/world/WorldMap.h>
#include <mrpt/maps/COctoMap.h>
#include <mrpt/math/wrap2pi.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CObservationBearingRange.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/obs/CObservationVelodyneScan.h>
#include <mrpt/poses/CPose3DInterpolator.h>
#include <mrpt/system/os.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <sstream>

namespace cinechaser {
namespace fs = std::filesystem;
namespace {

using PosePath = std::vector<std::pair<Timestamp, mrpt::poses::CPose3D>>;

std::string stemOf(const std::string& path) { return fs::path(path).stem().string(); }

std::string dirOf(const std::string& path) {
  const std::string d = fs::path(path).parent_path().string();
  return d.empty() ? std::string(".") : d;
}

/// Pose on `path` at t: positions and angles interpolated linearly between the two
/// neighbouring poses (yaw along the shorter arc); none outside the path's time span.
std::optional<mrpt::poses::CPose3D> poseAt(const PosePath& path, Timestamp t) {
  if (path.empty() || t < path.front().first || t > path.back().first) return std::nullopt;
  const auto it = std::lower_bound(path.begin(), path.end(), t,
                                   [](const auto& a, Timestamp b) { return a.first < b; });
  if (it->first == t || it == path.begin()) return it->second;
  const auto& [t0, p0] = *(it - 1);
  const auto& [t1, p1] = *it;
  const double u = secondsBetween(t0, t) / secondsBetween(t0, t1);
  auto lerp = [u](double a, double b) { return a + u * (b - a); };
  return mrpt::poses::CPose3D(lerp(p0.x(), p1.x()), lerp(p0.y(), p1.y()), lerp(p0.z(), p1.z()),
                              p0.yaw() + u * mrpt::math::wrapToPi(p1.yaw() - p0.yaw()),
                              lerp(p0.pitch(), p1.pitch()), lerp(p0.roll(), p1.roll()));
}

/// The rawlog's content the playback needs, gathered in one pass.
struct RawlogContent {
  struct OdometryEvent {
    Timestamp stamp{};
    bool from_action = false;        ///< CActionRobotMovement2D (else CObservationOdometry)
    mrpt::poses::CPose2D increment;  ///< motion since the previous event of the same kind
    mrpt::obs::CObservation2DRangeScan::Ptr scan;  ///< or a 2D scan (no increment)
  };
  std::vector<OdometryEvent> events;  ///< odometry increments and 2D scans in rawlog order
  std::vector<std::pair<TimedPoint, std::string>>
      robot_poses;  ///< CObservationRobotPose means and labels
  std::vector<mrpt::obs::CObservationBearingRange::Ptr> bearings;
  std::vector<mrpt::obs::CObservation::Ptr> scans_3d;
  std::size_t actions = 0, odometry_observations = 0;
};

bool labelMatches(const std::string& wanted, const std::string& label) {
  return wanted.empty() || wanted == label;
}

RawlogContent readRawlog(const std::string& path, PlaybackInputStats& stats,
                         const std::string& scan3d_label) {
  RawlogContent rc;
  RawlogReader reader(path);
  RawlogReader::Entry e;
  std::optional<mrpt::poses::CPose2D> last_odometry;
  auto handle = [&](const mrpt::obs::CObservation::Ptr& o) {
    if (!o) return;
    ++stats.classes[o->GetRuntimeClass()->className];
    using namespace mrpt::obs;
    if (auto rp = std::dynamic_pointer_cast<CObservationRobotPose>(o)) {
      const auto m = rp->pose.mean;
      rc.robot_poses.push_back({TimedPoint{rp->timestamp, {m.x(), m.y(), m.z()}}, rp->sensorLabel});
    } else if (auto br = std::dynamic_pointer_cast<CObservationBearingRange>(o)) {
      rc.bearings.push_back(br);
    } else if (auto od = std::dynamic_pointer_cast<CObservationOdometry>(o)) {
      ++rc.odometry_observations;
      if (last_odometry)
        rc.events.push_back({od->timestamp, false, od->odometry - *last_odometry, nullptr});
      last_odometry = od->odometry;
    } else if (auto scan = std::dynamic_pointer_cast<CObservation2DRangeScan>(o)) {
      rc.events.push_back({scan->timestamp, false, {}, scan});
    } else if ((std::dynamic_pointer_cast<CObservation3DRangeScan>(o) ||
                std::dynamic_pointer_cast<CObservationPointCloud>(o) ||
                std::dynamic_pointer_cast<CObservationVelodyneScan>(o)) &&
               labelMatches(scan3d_label, o->sensorLabel)) {
      rc.scans_3d.push_back(o);
    }
  };
  while (reader.next(e)) {
    ++stats.entries;
    if (e.actions) {
      if (auto move = e.actions->getBestMovementEstimation()) {
        ++stats.classes[move->GetRuntimeClass()->className];
        ++rc.actions;
        Timestamp t = move->timestamp;
        if (t == INVALID_TIMESTAMP && e.frame && e.frame->size() > 0)
          t = (*e.frame->begin())->timestamp;
        rc.events.push_back({t, true, move->poseChange->getMeanVal(), nullptr});
      }
    }
    if (e.frame)
      for (const auto& o : *e.frame) handle(o);
    handle(e.observation);
  }
  stats.objects = reader.objectsRead();
  return rc;
}

/// Odometry increments integrated from the identity, one pose per increment (stamped).
PosePath integrateOdometry(const RawlogContent& rc, bool actions) {
  PosePath path;
  mrpt::poses::CPose2D pose;
  for (const auto& ev : rc.events) {
    if (ev.scan || ev.from_action != actions || ev.stamp == INVALID_TIMESTAMP) continue;
    pose = pose + ev.increment;
    if (!path.empty() && ev.stamp <= path.back().first) continue;
    path.push_back({ev.stamp, mrpt::poses::CPose3D(pose)});
  }
  return path;
}

/// The poses of a path file: CPose3DInterpolator text (full poses) or CSV t,x,y,z (yaw along the
/// motion).
PosePath readPathFile(const std::string& file) {
  PosePath path;
  const std::string ext = fs::path(file).extension().string();
  if (ext == ".csv") {
    const TimedPoints pts = readTrajectoryCsv(file);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto& a = pts[i].position;
      const auto& b = pts[std::min(i + 1, pts.size() - 1)].position;
      const auto& c = i + 1 < pts.size() ? a : pts[i > 0 ? i - 1 : 0].position;
      const double yaw =
          i + 1 < pts.size() ? std::atan2(b.y - a.y, b.x - a.x) : std::atan2(a.y - c.y, a.x - c.x);
      path.push_back({pts[i].stamp, mrpt::poses::CPose3D(a.x, a.y, a.z, yaw, 0, 0)});
    }
    return path;
  }
  readTrajectoryPoseInterpolator(file);  // the checked reader: throws InputFileError on a bad file
  mrpt::poses::CPose3DInterpolator interp;
  interp.loadFromTextFile(file);
  for (const auto& [t, p] : interp) path.push_back({t, mrpt::poses::CPose3D(p)});
  return path;
}

std::string countsText(const std::map<std::string, std::size_t>& m) {
  std::string s;
  for (const auto& [k, v] : m) s += (s.empty() ? "" : ", ") + k + " x" + std::to_string(v);
  return s.empty() ? "nothing" : s;
}

/// Target observations of the configured source, before ordering and thinning.
TimedPoints targetCandidates(const PlaybackScenario& ps, const RawlogContent& rc,
                             const PosePath& robot, PlaybackInputStats& stats) {
  const PlaybackTargetOptions& to = ps.target;
  TimedPoints out;
  if (to.source == PlaybackTargetOptions::Source::kRobot) {
    for (const auto& [t, p] : robot) out.push_back({t, {p.x(), p.y(), p.z()}});
  } else if (to.source == PlaybackTargetOptions::Source::kRobotPose) {
    for (const auto& [obs, label] : rc.robot_poses)
      if (labelMatches(to.sensor_label, label)) out.push_back(obs);
  } else if (to.source == PlaybackTargetOptions::Source::kBearingRange) {
    for (const auto& br : rc.bearings) {
      if (!labelMatches(to.sensor_label, br->sensorLabel)) continue;
      const mrpt::obs::CObservationBearingRange::TMeasurement* m = nullptr;
      for (const auto& s : br->sensedData)
        if (to.landmark_id < 0 || s.landmarkID == to.landmark_id) {
          m = &s;
          break;
        }
      if (!m) {
        ++stats.dropped_no_landmark;
        continue;
      }
      const auto pose = poseAt(robot, br->timestamp);
      if (!pose) {
        ++stats.dropped_no_robot_pose;
        continue;
      }
      // MRPT convention: yaw is the azimuth, pitch the negative elevation.
      const double r = m->range, c = std::cos(m->pitch);
      const mrpt::poses::CPose3D sensor = *pose + br->sensorLocationOnRobot;
      const mrpt::math::TPoint3D local{r * c * std::cos(m->yaw), r * c * std::sin(m->yaw),
                                       -r * std::sin(m->pitch)};
      out.push_back({br->timestamp, sensor.composePoint(local)});
    }
  } else {  // planned
    const auto waypoints = parsePointList(to.waypoints, "playback.target", "waypoints");
    const FloorPathResult fp = planFloorPath(ps.scenario.collision_grid, waypoints, to.clearance);
    if (fp.status != FloorPathResult::Status::kOk)
      throw ConfigError(std::string("[playback.target] source = planned: ") + toString(fp.status) +
                        ": " + fp.message);
    stats.floor_path_length = fp.length;
    stats.floor_path_clearance = fp.min_clearance;
    std::vector<double> times{0};
    for (std::size_t i = 1; i < fp.path.size(); ++i)
      times.push_back(times.back() +
                      std::hypot(fp.path[i].x - fp.path[i - 1].x, fp.path[i].y - fp.path[i - 1].y) /
                          to.speed);
    const PiecewiseLinearTrajectory route(times, fp.path);
    const double period = 1.0 / to.observation_rate;
    const Timestamp t0 = timestampFromSeconds(to.start_time);
    const int n = static_cast<int>(std::floor(route.endTime() / period + 1e-9));
    for (int k = 0; k <= n; ++k)
      out.push_back({addSeconds(t0, k * period), route.position(k * period)});
  }
  for (auto& o : out) o.position.z += to.z_offset;
  return out;
}

/// Sorts, drops non-finite positions and stamps, positions far outside the map (nearMap) and
/// non-increasing stamps, thins by min_period, cuts at duration.
TimedPoints filterObservations(TimedPoints c, const PlaybackOptions& po,
                               const PlaybackTargetOptions& to, const mrpt::math::TBoundingBox& map,
                               PlaybackInputStats& stats) {
  stats.target_candidates = c.size();
  std::stable_sort(c.begin(), c.end(),
                   [](const TimedPoint& a, const TimedPoint& b) { return a.stamp < b.stamp; });
  TimedPoints out;
  for (const auto& o : c) {
    if (!isFinite(o.position) || o.stamp == INVALID_TIMESTAMP) {
      ++stats.dropped_not_finite;
    } else if (!nearMap(o.position, map)) {
      ++stats.dropped_far_from_map;
    } else if (!out.empty() && o.stamp <= out.back().stamp) {
      ++stats.dropped_out_of_order;
    } else if (!out.empty() && secondsBetween(out.back().stamp, o.stamp) < to.min_period) {
      ++stats.dropped_min_period;
    } else if (po.duration > 0 && !out.empty() &&
               secondsBetween(out.front().stamp, o.stamp) > po.duration) {
      ++stats.dropped_after_duration;
    } else {
      out.push_back(o);
    }
  }
  return out;
}

std::string noObservationMessage(const PlaybackScenario& ps, const RawlogContent& rc,
                                 const PosePath& robot, const PlaybackInputStats& stats) {
  std::ostringstream os;
  os << "no target observations: [playback.target] source = " << toString(ps.target.source);
  if (ps.target.source == PlaybackTargetOptions::Source::kRobotPose ||
      ps.target.source == PlaybackTargetOptions::Source::kBearingRange)
    os << ", sensor_label = '" << ps.target.sensor_label << "'";
  if (ps.target.source == PlaybackTargetOptions::Source::kRobotPose) {
    std::map<std::string, std::size_t> labels;
    for (const auto& rp : rc.robot_poses) ++labels[rp.second];
    os << " (CObservationRobotPose labels in the rawlog: " << countsText(labels) << ")";
  } else if (ps.target.source == PlaybackTargetOptions::Source::kBearingRange) {
    std::map<std::string, std::size_t> labels;
    for (const auto& b : rc.bearings) ++labels[b->sensorLabel];
    os << " (CObservationBearingRange labels: " << countsText(labels) << "; "
       << stats.dropped_no_landmark << " without landmark " << ps.target.landmark_id << ", "
       << stats.dropped_no_robot_pose << " outside the robot path of " << robot.size() << " poses)";
  } else if (ps.target.source == PlaybackTargetOptions::Source::kRobot) {
    os << " ([playback.robot] path = " << toString(ps.robot.path) << " gave " << robot.size()
       << " poses)";
  }
  if (const std::string dropped = droppedObservationsText(stats); !dropped.empty())
    os << "; dropped " << dropped;
  os << "; the rawlog holds " << stats.entries << " entries: " << countsText(stats.classes);
  return os.str();
}

/// The 3D scans inserted into an OctoMap at the robot's poses.
WorldMap octoMapFromScans(const RawlogContent& rc, const PosePath& robot,
                          const PlaybackOctoMapOptions& oo, PlaybackInputStats& stats,
                          const std::string& rawlog) {
  mrpt::maps::COctoMap octo(oo.resolution);
  octo.insertionOptions.maxrange = oo.max_range;
  for (const auto& o : rc.scans_3d) {
    std::optional<mrpt::poses::CPose3D> pose =
        robot.empty() ? mrpt::poses::CPose3D() : poseAt(robot, o->timestamp);
    if (!pose) continue;
    if (auto s3 = std::dynamic_pointer_cast<mrpt::obs::CObservation3DRangeScan>(o)) s3->load();
    if (octo.insertObservation(*o, *pose)) ++stats.scans_3d_inserted;
  }
  if (stats.scans_3d_inserted == 0)
    throw InputFileError(rawlog,
                         "[playback.map] source = scans_3d: no 3D scan (CObservation3DRangeScan, "
                         "CObservationPointCloud, CObservationVelodyneScan) could be inserted (" +
                             std::to_string(rc.scans_3d.size()) + " found)");
  return WorldMap::fromOctoMap(octo, "octomap of the 3D scans of '" + rawlog + "'");
}

}  // namespace

std::string droppedObservationsText(const PlaybackInputStats& stats) {
  std::ostringstream os;
  if (stats.dropped_not_finite > 0)
    os << stats.dropped_not_finite << " target observation(s) with a non-finite position or stamp";
  if (stats.dropped_far_from_map > 0)
    os << (os.tellp() > 0 ? ", " : "") << stats.dropped_far_from_map
       << (stats.dropped_not_finite > 0 ? "" : " target observation(s)") << " more than "
       << kTargetMapMargin << " m outside the map's bounds";
  return os.str();
}

const std::vector<std::string>& playbackSections() {
  static const std::vector<std::string> s = {
      "playback",        "playback.target", "playback.robot",   "playback.map", "playback.octomap",
      "world",           "world.collision", "world.visibility", "laser_map",    "camera",
      "pipeline",        "prediction",      "preplanner",       "smoother",     "navigator",
      "prediction_eval", "via_points",      "output",           "mapping"};
  return s;
}

bool isPlaybackFile(const std::string& ini_path) {
  mrpt::config::CConfigFileMemory cfg;
  loadLayeredIni(ini_path, cfg);
  return cfg.sectionExists("playback");
}

void applyPlaybackOverrides(mrpt::config::CConfigFileMemory& cfg,
                            const std::vector<std::string>& overrides) {
  applyOverrides(cfg, overrides, playbackSections());
}

std::string resolvePlaybackPath(const std::string& base_dir, const std::string& value) {
  const std::string kPrefix = "mrpt:";
  if (value.rfind(kPrefix, 0) != 0) return resolvePath(base_dir, value);
  const std::string rel = value.substr(kPrefix.size());
  const std::string share = mrpt::system::find_mrpt_shared_dir();
  if (rel.empty() || fs::path(rel).is_absolute())
    throw InputFileError(
        value, "expected mrpt:<path inside MRPT's shared folder>, e.g. mrpt:datasets/<file>");
  if (share.empty())
    throw InputFileError(value,
                         "MRPT's shared folder was not found (is Debian's mrpt-common installed?)");
  const fs::path path = fs::path(share) / rel;
  if (!fs::is_regular_file(path))
    throw InputFileError(path.string(), "no such file in MRPT's shared folder (" + share +
                                            "; Debian's mrpt-common installs the datasets)");
  return path.string();
}

PlaybackScenario loadPlaybackScenario(const std::string& ini_path,
                                      const std::vector<std::string>& overrides) {
  mrpt::config::CConfigFileMemory cfg;
  std::map<std::string, std::string> dirs;
  loadLayeredIni(ini_path, cfg, &dirs);
  applyPlaybackOverrides(cfg, overrides);
  requireKnownSections(cfg, playbackSections(), ini_path);
  // Relative files are taken from the folder of the file that named them.
  auto fileOption = [&](const std::string& section, const std::string& key) {
    return resolveFileOption(cfg, dirs, section, key, dirOf(ini_path), resolvePlaybackPath);
  };
  PlaybackScenario ps;
  ps.rawlog_path = fileOption("playback", "rawlog");
  fileOption("playback.robot", "file");
  fileOption("world", "path");
  fileOption("mapping", "prior");

  Scenario& sc = ps.scenario;
  loadOptionsStrict(ps.playback, cfg, "playback");
  loadOptionsStrict(ps.target, cfg, "playback.target");
  loadOptionsStrict(ps.robot, cfg, "playback.robot");
  loadOptionsStrict(ps.map, cfg, "playback.map");
  loadOptionsStrict(ps.prediction_eval, cfg, "prediction_eval");
  loadOptionsStrict(ps.via_point_placement, cfg, "via_points");
  PlaybackOctoMapOptions octo_opts;
  loadOptionsStrict(octo_opts, cfg, "playback.octomap");
  LaserScanMapOptions laser_opts;
  loadOptionsStrict(laser_opts, cfg, "laser_map");
  sc.name = ps.playback.name.empty() ? stemOf(ini_path) : ps.playback.name;
  requireOption(runNameProblem(sc.name).empty(), "playback", "name", sc.name,
                runNameProblem(sc.name) + " (taken from the INI file's name when not set)");
  sc.ini_path = ini_path;
  loadChaseSections(cfg, sc);  // before the rawlog is read, so that a typo fails early
  if (ps.rawlog_path.empty() && ps.target.source != PlaybackTargetOptions::Source::kPlanned)
    throw ConfigError(
        ini_path +
        ": [playback] rawlog is empty (only [playback.target] source = planned needs none)");

  RawlogContent rc;
  if (!ps.rawlog_path.empty()) rc = readRawlog(ps.rawlog_path, ps.stats, octo_opts.sensor_label);

  // The robot's path, when something needs it.
  const bool need_scans = ps.map.source == PlaybackMapOptions::Source::kLaserScans ||
                          ps.robot.path == PlaybackRobotOptions::Path::kScanMatched;
  std::optional<LaserScanMapBuilder> builder;
  bool use_actions = ps.robot.odometry == PlaybackRobotOptions::Odometry::kActions ||
                     (ps.robot.odometry == PlaybackRobotOptions::Odometry::kAuto && rc.actions > 0);
  if (need_scans) {
    builder.emplace(laser_opts);
    for (const auto& ev : rc.events) {
      if (ev.scan)
        builder->addScan(*ev.scan);
      else if (ev.from_action == use_actions)
        builder->addOdometry(ev.increment);
    }
    if (builder->stats().scans == 0)
      throw InputFileError(ps.rawlog_path,
                           "no 2D laser scan (CObservation2DRangeScan) to build the " +
                               std::string(ps.map.source == PlaybackMapOptions::Source::kLaserScans
                                               ? "map"
                                               : "scan-matched path") +
                               " from; the rawlog holds " + countsText(ps.stats.classes));
    ps.stats.laser = builder->stats();
  }
  const bool need_robot = ps.target.source == PlaybackTargetOptions::Source::kRobot ||
                          ps.target.source == PlaybackTargetOptions::Source::kBearingRange ||
                          ps.map.source == PlaybackMapOptions::Source::kScans3d;
  PosePath robot;
  if (need_robot) {
    if (ps.robot.path == PlaybackRobotOptions::Path::kFile) {
      robot = readPathFile(cfg.read_string("playback.robot", "file", ""));
    } else if (ps.robot.path == PlaybackRobotOptions::Path::kScanMatched) {
      for (std::size_t i = 0; i < builder->poses().size(); ++i)
        if (robot.empty() || builder->stamps()[i] > robot.back().first)
          robot.push_back({builder->stamps()[i], mrpt::poses::CPose3D(builder->poses()[i])});
    } else {
      robot = integrateOdometry(rc, use_actions);
      ps.stats.odometry_source = robot.empty() ? "" : (use_actions ? "actions" : "observations");
      ps.stats.odometry_increments = robot.size();
    }
    if (robot.empty() && ps.map.source != PlaybackMapOptions::Source::kScans3d)
      throw InputFileError(
          ps.rawlog_path,
          "no robot path: [playback.robot] path = " + std::string(toString(ps.robot.path)) +
              ", odometry = " + toString(ps.robot.odometry) + " found nothing; the rawlog holds " +
              countsText(ps.stats.classes));
  }
  ps.robot_path = robot;

  // The map first: observations far outside its bounds are dropped before they size the fields.
  std::optional<WorldMap> world;
  mrpt::math::TBoundingBox map_box;
  if (ps.map.source == PlaybackMapOptions::Source::kLaserScans) {
    const GridGeometry g = builder->grid().geometry();  // grid() returns a copy
    map_box = {g.min, g.max()};
  } else {
    world = ps.map.source == PlaybackMapOptions::Source::kWorld
                ? WorldMap::fromConfig(cfg, "world", dirOf(ini_path))
                : octoMapFromScans(rc, robot, octo_opts, ps.stats, ps.rawlog_path);
    map_box = world->bounds();
  }

  // The target observations (a planned path needs the collision grid: after the fields).
  const bool planned = ps.target.source == PlaybackTargetOptions::Source::kPlanned;
  if (!planned)
    ps.observations = filterObservations(targetCandidates(ps, rc, robot, ps.stats), ps.playback,
                                         ps.target, map_box, ps.stats);
  const auto noObservations = [&] {
    if (ps.observations.empty())
      throw InputFileError(ps.rawlog_path.empty() ? ini_path : ps.rawlog_path,
                           noObservationMessage(ps, rc, robot, ps.stats));
  };
  if (!planned) noObservations();

  // The map and the fields, over the target's path (or the planned path's waypoints).
  if (ps.map.source == PlaybackMapOptions::Source::kLaserScans) {
    sc.collision_grid = builder->grid();
    sc.visibility_grid = sc.collision_grid;
    const auto& g = sc.collision_grid.geometry();
    std::ostringstream os;
    os << "walls from " << builder->stats().scans << " 2D scans (" << g.nx << "x" << g.ny << "x"
       << g.nz << " at " << g.resolution << " m, ICP " << (laser_opts.use_icp ? "on" : "off")
       << ")";
    sc.world_description = os.str();
    sc.map_bounds = {g.min, g.max()};
  } else {
    std::vector<mrpt::math::TPoint3D> path;
    if (planned) {
      path = parsePointList(ps.target.waypoints, "playback.target", "waypoints");
      for (auto& w : path) w.z += ps.target.z_offset;
    } else {
      for (const auto& o : ps.observations) path.push_back(o.position);
    }
    const FlightEnvelope envelope = flightEnvelope(path, sc.chase, ps.playback.harness);
    rasterizeWorld(*world, cfg, sc, &envelope);
  }
  computeFields(sc, ps.map.source == PlaybackMapOptions::Source::kLaserScans);
  loadMappingSection(cfg, dirOf(ini_path), sc);
  if (planned) {
    ps.observations = filterObservations(targetCandidates(ps, rc, robot, ps.stats), ps.playback,
                                         ps.target, map_box, ps.stats);
    noObservations();
  }
  sc.target = PiecewiseLinearTrajectory::fromTimedPoints(ps.observations);
  if (ps.playback.via_points == "auto") {
    sc.via_points = placeViaPoints(ps.observations, ps.via_point_placement);
    if (sc.via_points.empty()) sc.via_points.push_back(ps.observations.back().position);
  } else {
    sc.via_points = parsePointList(ps.playback.via_points, "playback", "via_points");
    const auto& g = sc.collision_grid.geometry();
    for (const auto& v : sc.via_points)
      requireOption(nearMap(v, g), "playback", "via_points", v.asString(),
                    "more than " + std::to_string(static_cast<int>(kTargetMapMargin)) +
                        " m outside the map's grid " + g.min.asString() + " .. " +
                        g.max().asString());
  }
  CheckKeys keys;
  keys.run_section = "playback";
  keys.target_keys = "[playback.target] source, z_offset";
  keys.frame_keys =
      "[playback.robot] path (file: poses in the map's frame, e.g. from MRPT's pf-localization) "
      "or [playback.map] source";
  const auto found = checkBeforeRun(sc, ps.playback.harness, keys);
  sc.warnings.insert(sc.warnings.end(), found.begin(), found.end());
  sc.config.setContent(cfg.getContent());
  return ps;
}

}  // namespace cinechaser
