// Checks before a run (checkBeforeRun), CSV targets' z_offset and via_points = auto, and the
// fields bounded by the content: each silent case of a map that does not fit the target becomes
// an error or a warning that names its cause and the key to change.
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/simulation/RunVerdict.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/ScenarioChecks.h>
#include <cinechaser/world/RasterOptions.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "ScratchFiles.h"

namespace cinechaser {
namespace {

namespace fs = std::filesystem;

constexpr double kTol = 1e-9;  // [m] positions read from a CSV and shifted

fs::path dir() { return test::scratchDir("cinechaser_scenario_checks_test"); }

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

/// 8 m x 8 m of ground (top at z = 0) with a 1 m block at (2, 2), 2 m tall.
std::string worldBase() {
  const std::string world =
      write("world.ini",
            "[bounds]\nmin = -4 -4 -0.2\nmax = 4 4 4\n[ground]\ntype = ground\nz = 0\n"
            "thickness = 0.2\nmin = -4 -4\nmax = 4 4\n[b]\ntype = box\ncenter = 2 2\n"
            "size = 1 1\nheight = 2\n");
  return "[include]\nfiles = " + std::string(CINECHASER_SOURCE_DIR) +
         "/config/planner.ini\n[world]\nsource = primitives\npath = " + world +
         "\n[world.collision]\nresolution = 0.1\n[world.visibility]\nresolution = 0.1\n";
}

/// A CSV target along y = -2.5 from x = -3 to x = 3 at 0.5 m/s, at height z.
std::string straightCsv(const std::string& name, double z, double dy = 0) {
  std::string s = "t,x,y,z\n";
  for (int k = 0; k <= 12; ++k)
    s += std::to_string(k) + "," + std::to_string(-3.0 + 0.5 * k) + "," +
         std::to_string(-2.5 + dy) + "," + std::to_string(z) + "\n";
  return write(name, s);
}

std::string csvScenario(const std::string& name, const std::string& csv,
                        const std::string& target_extra = "", const std::string& extra = "") {
  return write(name + ".ini",
               worldBase() + "[target]\ntype = csv\nfile = " + csv + "\n" + target_extra + extra);
}

template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

void expectAll(const std::string& text, const std::vector<std::string>& parts) {
  for (const auto& p : parts)
    EXPECT_NE(text.find(p), std::string::npos) << p << " not in: " << text;
}

TEST(ScenarioChecks, ATargetOnTheFloorPassesWithoutWarnings) {
  const Scenario sc = loadScenario(csvScenario("on_floor", straightCsv("on_floor.csv", 0.0)));
  EXPECT_TRUE(sc.warnings.empty()) << sc.warnings.front();
  const TargetPathReport r = classifyTargetPath(sc);
  EXPECT_EQ(r.samples, 121u);
  EXPECT_EQ(r.occupied, 0);
  EXPECT_EQ(r.outside, 0);
  EXPECT_EQ(r.below_floor, 0);
}

TEST(ScenarioChecks, ATargetInsideTheFloorSlabIsAnErrorNamingZOffset) {
  const std::string ini = csvScenario("in_slab", straightCsv("in_slab.csv", -0.15));
  expectAll(errorOf([&] { loadScenario(ini); }),
            {"below the floor for 100 %", "floor top at z = 0.00", "[target] file, z_offset"});
  // The same path lifted by z_offset loads, every position shifted by exactly that.
  const Scenario sc = loadScenario(ini, {"target.z_offset=0.15"});
  EXPECT_TRUE(sc.warnings.empty());
  EXPECT_NEAR(sc.target.position(sc.target.startTime()).z, 0.0, kTol);
  EXPECT_NEAR(sc.target.points().back().z, 0.0, kTol);
}

TEST(ScenarioChecks, ZOffsetIsForFileTargetsOnly) {
  const std::string ini = write("scripted_offset.ini",
                                worldBase() +
                                    "[target]\ntype = scripted\nwaypoints = -3 -2.5 0; 3 -2.5 0\n"
                                    "z_offset = 0.3\n");
  expectAll(errorOf([&] { loadScenario(ini); }),
            {"[target] z_offset = 0.3", "csv, interpolator and rawlog targets only"});
}

TEST(ScenarioChecks, APathPartlyThroughAnObstacleIsAWarningAndDegradesTheVerdict) {
  // Along y = 2 the path crosses the block (x in [1.5, 2.5]) for 1 m of its 6 m.
  const Scenario sc =
      loadScenario(csvScenario("through_block", straightCsv("through_block.csv", 0.0, 4.5)));
  ASSERT_EQ(sc.warnings.size(), 1u);
  expectAll(sc.warnings[0], {"inside obstacles for 1", "%", "[target] file, z_offset"});
  const TargetPathReport r = classifyTargetPath(sc);
  EXPECT_NEAR(r.occupied, 1.0 / 6.0, 0.03);
  EXPECT_NEAR(r.first_occupied_t, 9.0, 0.3);  // x = 1.5 at t = 9 s
  // The run record carries the warning into the verdict.
  RunRecord run;
  run.warnings = sc.warnings;
  RunSample a, b;
  a.t = 0;
  b.t = 1;
  b.chaser = {1, 0, 0};
  b.target = {1, 0, 0};
  a.line_of_sight_free = b.line_of_sight_free = a.in_fov = b.in_fov = true;
  a.phi_chaser = b.phi_chaser = 1;
  run.samples = {a, b};
  RunMetrics m = computeMetrics(run);
  m.replans = 10;
  const RunVerdict v = computeVerdict(run, m);
  EXPECT_EQ(v.level, VerdictLevel::kDegraded);
  ASSERT_EQ(v.reasons.size(), 1u);
  expectAll(v.reasons[0], {"warning before the run", "inside obstacles"});
  run.warnings.clear();
  EXPECT_EQ(computeVerdict(run, m).level, VerdictLevel::kOk);
}

TEST(ScenarioChecks, ATargetMostlyOutsideTheMapIsAFrameError) {
  // Shifted by 20 m in y: a path recorded in another frame than the map's.
  const std::string ini = csvScenario("other_frame", straightCsv("other_frame.csv", 0.0, 20));
  expectAll(errorOf([&] { loadScenario(ini); }),
            {"frame disagrees with the map", "outside the map's bounds", "(100 %)",
             "[target] file, z_offset"});
}

TEST(ScenarioChecks, ATargetMostlyInsideAnObstacleIsAFrameError) {
  // Inside the map's bounds, but 10 of its 12 s inside the block at (2, 2): not the map's frame.
  std::string s = "t,x,y,z\n";
  for (int k = 0; k <= 12; ++k)
    s += std::to_string(k) + "," + std::to_string(k <= 1 ? 0.5 + k : 1.7 + 0.05 * (k - 2)) +
         ",2,0.5\n";
  const std::string ini = csvScenario("in_block", write("in_block.csv", s));
  expectAll(errorOf([&] { loadScenario(ini); }),
            {"frame disagrees with the map", "occupied (92 %)", "[target] file, z_offset"});
}

TEST(ScenarioChecks, ATargetBrieflyBelowTheFloorIsAWarning) {
  // 2 of its 12 s inside the floor slab (z = -0.15 under a top at 0): a warning, not an error.
  std::string s = "t,x,y,z\n";
  for (int k = 0; k <= 12; ++k)
    s += std::to_string(k) + "," + std::to_string(-3.0 + 0.5 * k) + ",-2.5," +
         (k == 5 || k == 6 ? "-0.15" : "0") + "\n";
  const Scenario sc = loadScenario(csvScenario("dip", write("dip.csv", s)));
  // Below the floor (first), and so inside the floor's obstacle.
  ASSERT_GE(sc.warnings.size(), 1u);
  expectAll(sc.warnings[0], {"below the floor for", "check [target] file, z_offset"});
  for (std::size_t i = 1; i < sc.warnings.size(); ++i)
    expectAll(sc.warnings[i], {"inside obstacles"});
}

TEST(ScenarioChecks, AChaserStartInsideAnObstacleIsAnErrorNamingTheKey) {
  const std::string ini = csvScenario("start_in_block", straightCsv("start_in_block.csv", 0.0), "",
                                      "[simulation]\nchaser_start = 2 2 1\n");
  expectAll(errorOf([&] { loadScenario(ini); }),
            {"[simulation] chaser_start = 2 2 1", "inside an obstacle", "give a free point"});
}

TEST(ScenarioChecks, ViaPointsAutoPlacesThemAlongACsvPathAsPlaybackDoes) {
  // An L-shaped path: 5 m east, then 5 m north (a 90 deg turn), 0.5 m per second.
  std::string s = "t,x,y,z\n";
  TimedPoints path;
  for (int k = 0; k <= 19; ++k) {
    const double x = k <= 10 ? -3.0 + 0.5 * k : 2.0;
    const double y = k <= 10 ? -3.5 : -3.5 + 0.5 * (k - 10);
    s += std::to_string(k) + "," + std::to_string(x) + "," + std::to_string(y) + ",0\n";
  }
  const std::string csv = write("l_path.csv", s);
  const Scenario sc = loadScenario(csvScenario("l_auto", csv, "", "[via_points]\nspacing = 3\n"));
  for (std::size_t i = 0; i < sc.target.size(); ++i)
    path.push_back({addSeconds(Timestamp{}, sc.target.times()[i]), sc.target.points()[i]});
  ViaPointPlacementOptions placement;
  placement.spacing = 3;
  const auto expected = placeViaPoints(path, placement);
  ASSERT_GE(expected.size(), 3u);  // every 3 m and at the turn
  ASSERT_EQ(sc.via_points.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_NEAR((sc.via_points[i] - expected[i]).norm(), 0, kTol) << i;
  EXPECT_NEAR((sc.via_points.back() - sc.target.points().back()).norm(), 0, kTol);
  // none: no via-points; a list: exactly it.
  EXPECT_TRUE(loadScenario(csvScenario("l_none", csv, "via_points = none\n")).via_points.empty());
  const auto listed = loadScenario(csvScenario("l_list", csv, "via_points = 1 2 0.3\n")).via_points;
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_NEAR(listed[0].y, 2, kTol);
}

TEST(ScenarioChecks, FieldsCoverTheContentWithinTheFlightBand) {
  // The world's bounds reach z = 40 m, ten times its content's height (the block: 2 m tall);
  // the fields stop at the content's top, and below the flight band's top plus the margin.
  const std::string world =
      write("tall_bounds.ini",
            "[bounds]\nmin = -40 -40 -0.2\nmax = 40 40 40\n[ground]\ntype = ground\nz = 0\n"
            "thickness = 0.2\nmin = -4 -4\nmax = 4 4\n[b]\ntype = box\ncenter = 2 2\n"
            "size = 1 1\nheight = 2\n[tower]\ntype = box\ncenter = -3 3\nsize = 1 1\n"
            "height = 30\n");
  const std::string ini =
      write("tall_bounds_scenario.ini",
            "[include]\nfiles = " + std::string(CINECHASER_SOURCE_DIR) +
                "/config/planner.ini\n[world]\nsource = primitives\npath = " + world +
                "\n[target]\ntype = csv\nfile = " + straightCsv("tall.csv", 0.0) + "\n");
  const Scenario sc = loadScenario(ini);
  const GridGeometry& g = sc.collision_grid.geometry();
  const double band_top = std::min(sc.chase.preplanner.max_altitude,
                                   sc.chase.pipeline.target_height + sc.chase.preplanner.d_u);
  // In x and y: the content (-4 .. 4) and the target's path (-3 .. 3) with the chaser's reach.
  const double reach = sc.chase.preplanner.d_u + kEnvelopeSlack;
  EXPECT_NEAR(g.min.x, -3 - reach, g.resolution);
  EXPECT_NEAR(g.max().x, 3 + reach, g.resolution);
  EXPECT_NEAR(g.min.y, -2.5 - reach, g.resolution);
  EXPECT_NEAR(g.max().y, 4, kTol);
  EXPECT_NEAR(g.min.z, -0.2, kTol);
  EXPECT_NEAR(g.max().z, band_top + RasterOptions().content_margin, g.resolution);
  EXPECT_EQ(sc.visibility_grid.geometry().nz, sc.collision_grid.geometry().nz);
  // The bounds would hold more than 150 times as many cells (80 x 80 x 40.2 m).
  const double bounds_cells = 80 * 80 * 40.2 / std::pow(g.resolution, 3);
  EXPECT_LT(150.0 * g.size(), bounds_cells);
}

TEST(ScenarioChecks, A2DMapIsExtrudedAndAThinMapReadAs3DIsAWarning) {
  // A 2D laser map: the walls of a 6 m x 6 m room as points at the scanner's height.
  std::string xyz;
  for (int i = 0; i <= 60; ++i) {
    const double u = -3.0 + 0.1 * i;
    for (const auto& [x, y] : {std::pair{u, -3.0}, {u, 3.0}, {-3.0, u}, {3.0, u}})
      xyz += std::to_string(x) + " " + std::to_string(y) + " 0.3\n";
  }
  const std::string cloud = write("slab.xyz", xyz);
  std::string csv = "t,x,y,z\n";
  for (int k = 0; k <= 8; ++k)
    csv += std::to_string(k) + "," + std::to_string(-2 + 0.5 * k) + ",0,0\n";
  const std::string ini =
      write("slab.ini", "[include]\nfiles = " + std::string(CINECHASER_SOURCE_DIR) +
                            "/config/planner.ini\n[world]\nsource = points\npath = " + cloud +
                            "\n[target]\ntype = csv\nfile = " + write("slab.csv", csv) + "\n");
  // By default the flat map is extruded into walls, with a note and no warning.
  const Scenario walls = loadScenario(ini);
  EXPECT_TRUE(walls.warnings.empty()) << walls.warnings.front();
  expectAll(walls.world_description, {"note: a 2D map", "extruded to walls from z = 0 to 2.5 m"});
  EXPECT_EQ(walls.collision_grid.cellAt({3.0, 0.0, 2.0}), OccupancyGrid::kOccupied);
  // Read as 3D (extrude = false) it is a slab: a warning naming the keys.
  const Scenario sc = loadScenario(ini, {"world.extrude=false"});
  ASSERT_FALSE(sc.warnings.empty());
  expectAll(sc.warnings[0], {"the map's content is 0.", "thick in z", "a 2D map",
                             "[world] extrude = true", "[world] path"});
  EXPECT_NE(sc.collision_grid.cellAt({3.0, 0.0, 2.0}), OccupancyGrid::kOccupied);
  // The same with a hand-set box region: still the warning.
  const std::vector<std::string> box = {"world.extrude=false",
                                        "world.collision.region=box",
                                        "world.collision.region_min=-4 -4 0",
                                        "world.collision.region_max=4 4 4",
                                        "world.visibility.region=box",
                                        "world.visibility.region_min=-4 -4 0",
                                        "world.visibility.region_max=4 4 4"};
  const Scenario boxed = loadScenario(ini, box);
  ASSERT_FALSE(boxed.warnings.empty());
  expectAll(boxed.warnings[0], {"thick in z", "[world] extrude = true"});
  // The fields still cover the flight band above the slab.
  EXPECT_GE(sc.collision_grid.geometry().max().z, sc.chase.preplanner.d_u);
  // The 3D room of the other tests gives no such warning.
  EXPECT_TRUE(loadScenario(csvScenario("thick", straightCsv("thick.csv", 0.0))).warnings.empty());
}

}  // namespace
}  // namespace cinechaser
