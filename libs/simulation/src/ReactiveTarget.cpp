#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/simulation/ReactiveTarget.h>
#include <mrpt/kinematics/CVehicleSimul_DiffDriven.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/nav/reactive/CReactiveNavigationSystem.h>
#include <mrpt/nav/reactive/CRobot2NavInterfaceForSimulator.h>
#include <mrpt/system/CTicTac.h>
#include <mrpt/system/filesystem.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>

namespace cinechaser {
namespace {

constexpr double kEpoch = 1.0e9;  // [s] timestamps of the offline run: kEpoch + simulated time

/// The simulated robot as MRPT's navigator sees it: simulated-time stamps, obstacles from
/// the map slice (robot-centric), and the navigation events recorded.
class SliceRobot : public mrpt::nav::CRobot2NavInterfaceForSimulator_DiffDriven {
 public:
  SliceRobot(mrpt::kinematics::CVehicleSimul_DiffDriven& sim,
             const std::vector<mrpt::math::TPoint2D>& points, double range, double z)
      : CRobot2NavInterfaceForSimulator_DiffDriven(sim),
        sim_(sim),
        points_(points),
        range_(range),
        z_(z) {}

  bool getCurrentPoseAndSpeeds(mrpt::math::TPose2D& pose, mrpt::math::TTwist2D& vel,
                               mrpt::system::TTimeStamp& stamp, mrpt::math::TPose2D& odometry,
                               std::string& frame_id) override {
    const bool ok = CRobot2NavInterfaceForSimulator_DiffDriven::getCurrentPoseAndSpeeds(
        pose, vel, stamp, odometry, frame_id);
    stamp = mrpt::Clock::fromDouble(kEpoch + sim_.getTime());
    return ok;
  }

  bool senseObstacles(mrpt::maps::CSimplePointsMap& obstacles,
                      mrpt::system::TTimeStamp& stamp) override {
    obstacles.clear();
    stamp = mrpt::Clock::fromDouble(kEpoch + sim_.getTime());
    const mrpt::math::TPose2D& pose = sim_.getCurrentGTPose();
    const double c = std::cos(pose.phi), s = std::sin(pose.phi);
    for (const auto& p : points_) {
      const double dx = p.x - pose.x, dy = p.y - pose.y;
      if (dx * dx + dy * dy > range_ * range_) continue;
      obstacles.insertPoint(static_cast<float>(c * dx + s * dy),
                            static_cast<float>(-s * dx + c * dy), static_cast<float>(z_));
    }
    return true;
  }

  void sendWaypointReachedEvent(int index, bool /*reached_nSkipped*/) override {
    reached.push_back(index);
  }
  void sendNavigationEndEvent() override { ended = true; }
  void sendNavigationEndDueToErrorEvent() override { error = "navigation ended due to an error"; }
  void sendWaySeemsBlockedEvent() override { error = "the way seems blocked"; }

  std::vector<int> reached;
  bool ended = false;
  std::string error;

 private:
  mrpt::kinematics::CVehicleSimul_DiffDriven& sim_;
  const std::vector<mrpt::math::TPoint2D>& points_;
  double range_, z_;
};

/// MRPT's reactive navigator, with its delay statistics discarded at the end (its time
/// logger would otherwise print them: libraries do not print).
class QuietReactiveNavigator : public mrpt::nav::CReactiveNavigationSystem {
 public:
  using mrpt::nav::CReactiveNavigationSystem::CReactiveNavigationSystem;
  ~QuietReactiveNavigator() override {
    m_timlog_delays.clear(true);
    m_timlog_delays.enable(false);
  }
};

/// Centres of the occupied cells of slice k that have a non-occupied 4-neighbour (the
/// interior of an obstacle cannot be reached without crossing its boundary), and of the
/// cells on the grid's outer ring (the edge of the map is a wall: the robot stays on it).
std::vector<mrpt::math::TPoint2D> sliceBoundary(const OccupancyGrid& grid, int k) {
  const GridGeometry& g = grid.geometry();
  std::vector<mrpt::math::TPoint2D> out;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      if (i == 0 || j == 0 || i == g.nx - 1 || j == g.ny - 1) {
        const auto c = g.cellCenter(i, j, k);
        out.push_back({c.x, c.y});
        continue;
      }
      if (!grid.occupied(i, j, k)) continue;
      const int n[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& q : n)
        if (g.validCell(q[0], q[1], k) && !grid.occupied(q[0], q[1], k)) {
          const auto c = g.cellCenter(i, j, k);
          out.push_back({c.x, c.y});
          break;
        }
    }
  return out;
}

/// Silences an MRPT logger and forwards its messages to `logger` (when given).
void redirectLog(mrpt::system::COutputLogger& from, mrpt::system::COutputLogger* logger) {
  from.logging_enable_console_output = false;
  if (logger)
    from.logRegisterCallback(
        [logger](std::string_view msg, const mrpt::system::VerbosityLevel level,
                 std::string_view /*name*/, const mrpt::Clock::time_point /*stamp*/) {
          logger->logStr(level, std::string("[mrpt::nav] ") + std::string(msg));
        });
}

}  // namespace

void ReactiveTargetOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                               const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(dt, double, c, s);
  MRPT_LOAD_CONFIG_VAR(timeout, double, c, s);
  MRPT_LOAD_CONFIG_VAR(waypoint_radius, double, c, s);
  MRPT_LOAD_CONFIG_VAR(sense_range, double, c, s);
  MRPT_LOAD_CONFIG_VAR(waypoint_speed_ratio, double, c, s);
}

void ReactiveTargetOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                             const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(dt, "[s] robot simulation step = navigationStep period");
  MRPT_SAVE_CONFIG_VAR_COMMENT(timeout, "[s] simulated time allowed to reach the last waypoint");
  MRPT_SAVE_CONFIG_VAR_COMMENT(waypoint_radius, "[m] a waypoint is reached within this distance");
  MRPT_SAVE_CONFIG_VAR_COMMENT(sense_range, "[m] obstacle points farther than this are not sensed");
  MRPT_SAVE_CONFIG_VAR_COMMENT(waypoint_speed_ratio,
                               "speed at each waypoint / max speed (0: stop there)");
}

void ReactiveTargetOptions::validate(const std::string& s) const {
  requireOption(dt > 0 && dt <= 1, s, "dt", dt, "must be in (0, 1] s");
  requireOption(timeout > 0 && std::isfinite(timeout), s, "timeout", timeout, "must be > 0");
  requireOption(waypoint_radius > 0, s, "waypoint_radius", waypoint_radius, "must be > 0");
  requireOption(sense_range > 0, s, "sense_range", sense_range, "must be > 0");
  requireOption(waypoint_speed_ratio >= 0 && waypoint_speed_ratio <= 1, s, "waypoint_speed_ratio",
                waypoint_speed_ratio, "must be in [0, 1]");
}

const char* toString(ReactiveTargetResult::Status s) {
  switch (s) {
    case ReactiveTargetResult::Status::kCompleted:
      return "completed";
    case ReactiveTargetResult::Status::kTimeout:
      return "timeout";
    case ReactiveTargetResult::Status::kNavigationError:
      return "navigation_error";
  }
  return "?";
}

const std::vector<std::string>& reactiveNavigationSections() {
  static const std::vector<std::string> s = {"CAbstractNavigator",
                                             "CWaypointsNavigator",
                                             "CAbstractPTGBasedReactive",
                                             "CReactiveNavigationSystem",
                                             "CHolonomicFullEval",
                                             "CHolonomicND",
                                             "CHolonomicVFF",
                                             "CMultiObjectiveMotionOptimizerBase",
                                             "CMultiObjMotionOpt_Scalarization",
                                             "CPointCloudFilterByDistance"};
  return s;
}

ReactiveTargetResult simulateReactiveTarget(const ReactiveTargetInput& in,
                                            const ReactiveTargetOptions& opts,
                                            const mrpt::config::CConfigFileBase& mrpt_config,
                                            mrpt::system::COutputLogger* logger) {
  if (!in.grid || in.grid->geometry().empty())
    throw std::invalid_argument("simulateReactiveTarget: empty grid");
  if (in.waypoints.empty()) throw std::invalid_argument("simulateReactiveTarget: no waypoints");
  if (!isFinite(in.start))
    throw std::invalid_argument("simulateReactiveTarget: start is not finite");
  opts.validate("target.mrpt_nav");
  mrpt::system::CTicTac wall;
  const GridGeometry& g = in.grid->geometry();
  const int k = g.cellOf(in.start)[2];
  if (k < 0 || k >= g.nz) {
    throw std::invalid_argument("simulateReactiveTarget: start height z = " +
                                std::to_string(in.start.z) + " is outside the grid");
  }

  ReactiveTargetResult res;
  res.obstacle_points = sliceBoundary(*in.grid, k);
  mrpt::kinematics::CVehicleSimul_DiffDriven sim;
  SliceRobot robot(sim, res.obstacle_points, opts.sense_range, in.start.z);
  redirectLog(robot, logger);
  QuietReactiveNavigator nav(robot, false /*console*/, false /*log files*/);
  redirectLog(nav, logger);
  nav.enableTimeLog(false);
  // PTG look-up tables are cached in a private folder, removed at the end.
  static std::atomic<int> runs{0};
  const std::filesystem::path cache =
      std::filesystem::temp_directory_path() /
      ("cinechaser-ptg-" + std::to_string(::getpid()) + "-" + std::to_string(runs++));
  std::filesystem::create_directories(cache);
  struct RemoveDir {
    std::filesystem::path p;
    ~RemoveDir() {
      std::error_code ec;
      std::filesystem::remove_all(p, ec);
    }
  } remove_cache{cache};
  try {
    nav.loadConfigFile(mrpt_config);
    nav.params_abstract_ptg_navigator.ptg_cache_files_directory = cache.string();
    nav.initialize();
  } catch (const std::exception& e) {
    throw ConfigError(std::string("MRPT reactive navigation sections (") +
                      "CReactiveNavigationSystem, CAbstractPTGBasedReactive, ...): " + e.what());
  }

  const double heading =
      std::atan2(in.waypoints.front().y - in.start.y, in.waypoints.front().x - in.start.x);
  sim.setCurrentGTPose({in.start.x, in.start.y, heading});
  mrpt::nav::TWaypointSequence seq;
  for (const auto& w : in.waypoints)
    seq.waypoints.emplace_back(w.x, w.y, opts.waypoint_radius, false /*allow_skip*/, std::nullopt,
                               opts.waypoint_speed_ratio);
  nav.navigateWaypoints(seq);

  std::vector<double> times;
  std::vector<mrpt::math::TPoint3D> points;
  const auto record = [&] {
    const auto& p = sim.getCurrentGTPose();
    times.push_back(sim.getTime());
    points.push_back({p.x, p.y, in.start.z});
    res.poses.push_back(p);
  };
  record();
  res.waypoint_times.assign(in.waypoints.size(), std::numeric_limits<double>::quiet_NaN());
  res.status = ReactiveTargetResult::Status::kTimeout;
  while (true) {
    nav.navigationStep();
    for (int i : robot.reached)
      if (i >= 0 && i < static_cast<int>(in.waypoints.size()) && std::isnan(res.waypoint_times[i]))
        res.waypoint_times[i] = sim.getTime();
    if (robot.ended) {
      if (std::isnan(res.waypoint_times.back())) res.waypoint_times.back() = sim.getTime();
      res.status = ReactiveTargetResult::Status::kCompleted;
      break;
    }
    if (!robot.error.empty() || nav.getCurrentState() == mrpt::nav::CAbstractNavigator::NAV_ERROR) {
      res.status = ReactiveTargetResult::Status::kNavigationError;
      res.message = robot.error.empty() ? nav.getErrorReason().error_msg : robot.error;
      break;
    }
    if (sim.getTime() >= opts.timeout) {
      res.message =
          "the last waypoint was not reached within " + std::to_string(opts.timeout) + " s";
      break;
    }
    sim.simulateOneTimeStep(opts.dt);
    record();
  }
  nav.cancel();
  res.trajectory = PiecewiseLinearTrajectory(std::move(times), std::move(points));
  res.compute_ms = 1e3 * wall.Tac();
  return res;
}

}  // namespace cinechaser
