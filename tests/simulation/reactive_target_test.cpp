#include <cinechaser/simulation/ReactiveTarget.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/Simulator.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/RasterOptions.h>
#include <cinechaser/world/WorldMap.h>
#include <gtest/gtest.h>
#include <mrpt/math/CPolygon.h>
#include <mrpt/math/wrap2pi.h>

#include <cmath>
#include <string>
#include <vector>

namespace cinechaser {
namespace {

constexpr double kReachTol = 1e-9;  // [m] on top of the waypoint radius
constexpr double kSampleDt = 0.02;  // [s] collision check sampling along the trajectory
constexpr double kSpeedTol = 0.05;  // [-] relative, on the robot's max speed (discrete integration)

const std::string kScenario = std::string(CINECHASER_SHARE_DIR) + "/scenarios/mrpt_nav_target.ini";

// The scenario's merged configuration (MRPT's sections, [target.mrpt_nav]) and its collision grid.
struct CityFixture {
  mrpt::config::CConfigFileMemory cfg;
  OccupancyGrid grid;
  ReactiveTargetOptions opts;
  CityFixture() {
    loadLayeredIni(kScenario, cfg);
    const WorldMap world = WorldMap::loadFromConfigFile(kScenario, "world");
    RasterOptions rc;
    loadOptionsStrict(rc, cfg, "world.collision");
    grid = world.rasterize(rc);
    loadOptionsStrict(opts, cfg, "target.mrpt_nav");
  }
};
const CityFixture& city() {
  static const CityFixture f;
  return f;
}

// The robot polygon of [CReactiveNavigationSystem] (robot frame).
mrpt::math::TPolygon2D robotShape(const mrpt::config::CConfigFileBase& cfg) {
  std::vector<double> xs, ys;
  cfg.read_vector("CReactiveNavigationSystem", "RobotModel_shape2D_xs", std::vector<double>(), xs,
                  true);
  cfg.read_vector("CReactiveNavigationSystem", "RobotModel_shape2D_ys", std::vector<double>(), ys,
                  true);
  mrpt::math::TPolygon2D poly;
  for (std::size_t i = 0; i < xs.size(); ++i) poly.emplace_back(xs[i], ys[i]);
  return poly;
}

// Brute force: an occupied cell of the slice at height z (its centre, as MRPT senses it)
// inside the robot polygon placed at `pose`.
bool collides(const OccupancyGrid& grid, double z, const mrpt::math::TPolygon2D& shape,
              const mrpt::math::TPose2D& pose) {
  const GridGeometry& g = grid.geometry();
  const int k = g.cellOf({0, 0, z})[2];
  double r = 0;
  for (const auto& v : shape) r = std::max(r, v.norm());
  const auto lo = g.cellOf({pose.x - r, pose.y - r, z}), hi = g.cellOf({pose.x + r, pose.y + r, z});
  const double c = std::cos(pose.phi), s = std::sin(pose.phi);
  for (int j = lo[1]; j <= hi[1]; ++j)
    for (int i = lo[0]; i <= hi[0]; ++i) {
      if (!g.validCell(i, j, k) || !grid.occupied(i, j, k)) continue;
      const auto p = g.cellCenter(i, j, k);
      const double dx = p.x - pose.x, dy = p.y - pose.y;
      if (shape.contains({c * dx + s * dy, -s * dx + c * dy})) return true;
    }
  return false;
}

TEST(ReactiveTarget, ReachesEveryWaypointOfTheDefaultRouteWithoutCollision) {
  const auto& f = city();
  TargetOptions t;
  loadOptionsStrict(t, f.cfg, "target");
  const auto w = parsePointList(t.waypoints, "target", "waypoints");
  const ReactiveTargetInput in{&f.grid, w.front(), {w.begin() + 1, w.end()}};
  const ReactiveTargetResult res = simulateReactiveTarget(in, f.opts, f.cfg);
  ASSERT_EQ(res.status, ReactiveTargetResult::Status::kCompleted) << res.message;
  // Every waypoint (the via-points and the guide points) is passed within its radius, in order.
  const auto& times = res.trajectory.times();
  const auto& pts = res.trajectory.points();
  std::size_t next = 0;
  for (std::size_t i = 0; i < pts.size() && next < in.waypoints.size(); ++i)
    if (std::hypot(pts[i].x - in.waypoints[next].x, pts[i].y - in.waypoints[next].y) <=
        f.opts.waypoint_radius + kReachTol) {
      EXPECT_LE(std::abs(times[i] - res.waypoint_times[next]), f.opts.dt + kReachTol)
          << "waypoint " << next;
      ++next;
    }
  EXPECT_EQ(next, in.waypoints.size());
  // No occupied cell of the slice inside the robot's polygon, at every knot and in between.
  const auto shape = robotShape(f.cfg);
  std::size_t checked = 0;
  for (std::size_t i = 0; i + 1 < res.poses.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((times[i + 1] - times[i]) / kSampleDt)));
    for (int s = 0; s < n; ++s) {
      const double a = static_cast<double>(s) / n;
      const auto& p0 = res.poses[i];
      const auto& p1 = res.poses[i + 1];
      const mrpt::math::TPose2D p{p0.x + a * (p1.x - p0.x), p0.y + a * (p1.y - p0.y),
                                  p0.phi + a * mrpt::math::wrapToPi(p1.phi - p0.phi)};
      ASSERT_FALSE(collides(f.grid, in.start.z, shape, p))
          << "collision at t = " << times[i] << " s, pose " << p.asString();
      ++checked;
    }
  }
  EXPECT_GT(checked, res.poses.size());
  // The motion is MRPT's: it moves at up to robotMax_V_mps and takes its own time.
  const double v_max = f.cfg.read_double("CAbstractPTGBasedReactive", "robotMax_V_mps", 0, true);
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    EXPECT_LE(
        std::hypot(pts[i + 1].x - pts[i].x, pts[i + 1].y - pts[i].y) / (times[i + 1] - times[i]),
        v_max * (1 + kSpeedTol));
}

TEST(ReactiveTarget, BadInputIsRejected) {
  const auto& f = city();
  const ReactiveTargetInput no_waypoints{&f.grid, {-12.5, -12.5, 0.3}, {}};
  EXPECT_THROW(simulateReactiveTarget(no_waypoints, f.opts, f.cfg), std::invalid_argument);
  const ReactiveTargetInput ok{&f.grid, {-12.5, -12.5, 0.3}, {{-10, -12.5, 0.3}}};
  mrpt::config::CConfigFileMemory empty;  // no MRPT sections
  EXPECT_THROW(simulateReactiveTarget(ok, f.opts, empty), ConfigError);
  ReactiveTargetOptions bad = f.opts;
  bad.dt = 0;
  EXPECT_THROW(simulateReactiveTarget(ok, bad, f.cfg), ConfigError);
}

TEST(ReactiveTarget, BlockedRouteIsReportedNotHidden) {
  // A waypoint inside a building cannot be reached: a timeout (or MRPT's error), not a success.
  const auto& f = city();
  ReactiveTargetOptions o = f.opts;
  o.timeout = 20;
  const mrpt::math::TPoint3D inside{-2.2, -1.5, 0.3};  // centre of the 2 m x 5 m block b04_box
  ASSERT_TRUE(collides(f.grid, inside.z, robotShape(f.cfg),
                       {inside.x, inside.y, 0}));  // the check can fail
  const ReactiveTargetInput in{&f.grid, {-12.5, -12.5, 0.3}, {inside}};
  const ReactiveTargetResult res = simulateReactiveTarget(in, o, f.cfg);
  EXPECT_NE(res.status, ReactiveTargetResult::Status::kCompleted);
  EXPECT_FALSE(res.message.empty());
  EXPECT_TRUE(std::isnan(res.waypoint_times[0]));
}

TEST(ReactiveTarget, DroneChasesTheMrptTargetWithoutCollision) {
  // The scenario of the suite, on the first two via-points (a short route keeps it fast).
  const Scenario sc =
      loadScenario(kScenario, {"target.waypoints=-12.5 -12.5 0.3; 0 -12.5 0.3; 0 -10 0.3; 0 -4 0.3",
                               "target.via_points=0 -12.5 0.3; 0 -4 0.3"});
  ASSERT_EQ(sc.target_options.type, TargetOptions::Type::kMrptNav);
  EXPECT_NEAR(sc.target.position(sc.target.endTime()).y, -4, sc.simulation.harness.dt + 0.4);
  const RunRecord rec = simulate(sc);
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.0);
  EXPECT_GT(m.replans, 0);
  EXPECT_LT(m.mean_tracking_distance_m, 2 * sc.chase.preplanner.d_des);
}

}  // namespace
}  // namespace cinechaser
