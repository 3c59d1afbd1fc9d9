// End-to-end chases on every kind of map a user brings, each built here, with the shipped
// parameters and no map key set by hand: floors 1-3 voxels thick at odd heights with and without
// free space below, stepped ground, no floor, bounds ten times the content, a 2D gridmap, a 2D
// simplemap of laser scans, a 2D point map and a map with much unknown space. Each run must keep
// mean psi above 0.5 m where the line of sight is free, have no collision and end with the
// verdict ok.
#include <cinechaser/simulation/RunVerdict.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/Simulator.h>
#include <gtest/gtest.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>
#include <mrpt/serialization/CArchive.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "ScratchFiles.h"

namespace cinechaser {
namespace {

namespace fs = std::filesystem;

constexpr double kMinMeanPsi = 0.5;  // [m] the goal, where the line of sight is free
constexpr double kVoxel = 0.1;       // [m] the maps' voxel (the default raster resolution)
constexpr double kHalfSide = 6.0;    // [m] the maps cover x, y in [-6, 6]
constexpr double kPillarHeight = 2.5;

fs::path dir() { return test::scratchDir("cinechaser_map_kinds_test"); }

std::string write(const std::string& name, const std::string& text) {
  return test::writeBytes(dir(), name, text);
}

/// Two pillars beside the target's path, 1 m x 1 m: one 2 m north of its first leg, one 2 m east
/// of its second.
struct Pillar {
  double x, y;
};
const Pillar kPillars[] = {{0.0, -1.0}, {5.0, 0.0}};

bool inPillar(double x, double y) {
  for (const auto& p : kPillars)
    if (std::fabs(x - p.x) < 0.5 && std::fabs(y - p.y) < 0.5) return true;
  return false;
}

/// The target's route at height z: east along y = -3, then north along x = 3 (11.5 m).
std::string route(double z) {
  std::ostringstream os;
  os << "-3.5 -3 " << z << "; 3 -3 " << z << "; 3 2 " << z;
  return os.str();
}

struct Outcome {
  Scenario scenario;
  RunMetrics metrics;
  RunVerdict verdict;
  double mean_psi_seen = 0;  // [m] mean psi over the samples whose line of sight is free
};

/// Loads the scenario (the shipped planner.ini, the map and the target; nothing else), runs it.
Outcome chase(const std::string& name, const std::string& world, const std::string& waypoints) {
  const std::string ini =
      write(name + ".ini", "[include]\nfiles = " + std::string(CINECHASER_SOURCE_DIR) +
                               "/config/planner.ini\n[world]\n" + world +
                               "\n[target]\ntype = scripted\nwaypoints = " + waypoints + "\n");
  Outcome o{loadScenario(ini), {}, {}, 0};
  const RunRecord run = simulate(o.scenario);
  o.metrics = computeMetrics(run);
  o.verdict = computeVerdict(run, o.metrics);
  double sum = 0;
  std::size_t n = 0;
  for (const auto& s : run.samples)
    if (s.line_of_sight_free) {
      sum += s.psi;
      ++n;
    }
  o.mean_psi_seen = n > 0 ? sum / n : 0;
  return o;
}

void expectGoals(const Outcome& o) {
  // The figures, for doc/results.md (--gtest_output=xml).
  ::testing::Test::RecordProperty("mean_psi_seen_m", std::to_string(o.mean_psi_seen));
  ::testing::Test::RecordProperty("occlusion_s", std::to_string(o.metrics.occlusion_duration_s));
  ::testing::Test::RecordProperty("min_clearance_m", std::to_string(o.metrics.min_clearance_m));
  ::testing::Test::RecordProperty("replans", o.metrics.replans);
  ::testing::Test::RecordProperty("cells_per_field",
                                  std::to_string(o.scenario.collision_grid.geometry().size()));
  for (const auto& w : o.scenario.warnings) ADD_FAILURE() << "warning: " << w;
  EXPECT_EQ(o.metrics.collisions, 0) << o.scenario.world_description;
  EXPECT_GT(o.mean_psi_seen, kMinMeanPsi) << o.scenario.world_description;
  EXPECT_EQ(o.verdict.level, VerdictLevel::kOk) << o.verdict.summary();
  EXPECT_GT(o.metrics.replans, 50);
}

// ------------------------------------------------------------------ OctoMaps and point clouds

/// A sensor-built OctoMap: a floor of `layers` voxels whose bottom is at `floor_bottom`, the
/// pillars on it, free space above it up to 3.5 m where `seen(x, y)`, and (with `free_below`)
/// free space from 1 m under the floor.
std::string octoMap(const std::string& name, double floor_bottom, int layers, bool free_below,
                    const std::function<bool(double, double)>& seen) {
  octomap::OcTree tree(kVoxel);
  const int n = static_cast<int>(std::lround(2 * kHalfSide / kVoxel));
  const double top = floor_bottom + layers * kVoxel;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = -kHalfSide + (i + 0.5) * kVoxel, y = -kHalfSide + (j + 0.5) * kVoxel;
      const auto at = [&](double z, bool occupied) {
        tree.updateNode(
            octomap::point3d(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)),
            occupied, true);
      };
      for (int k = 0; k < layers; ++k) at(floor_bottom + (k + 0.5) * kVoxel, true);
      if (free_below)
        for (double z = floor_bottom - 1.0 + 0.5 * kVoxel; z < floor_bottom; z += kVoxel)
          at(z, false);
      const bool pillar = inPillar(x, y);
      for (double z = top + 0.5 * kVoxel; z < top + 3.5; z += kVoxel) {
        if (pillar && z < top + kPillarHeight)
          at(z, true);
        else if (seen(x, y))
          at(z, false);
      }
    }
  tree.updateInnerOccupancy();
  tree.prune();
  const std::string path = (dir() / name).string();
  EXPECT_TRUE(tree.writeBinary(path));
  return path;
}

bool everywhere(double, double) { return true; }

TEST(MapKinds, OctoMapWithAOneVoxelFloorAtZeroAndNothingBelow) {
  // The floor of the OctoMaps made elsewhere: one layer from 0 to 0.1 m (centres at 0.05).
  const std::string bt = octoMap("floor1.bt", 0.0, 1, false, everywhere);
  const Outcome o = chase("floor1", "source = octomap\npath = " + bt, route(0.1));
  EXPECT_NE(o.scenario.world_description.find("floor found"), std::string::npos)
      << o.scenario.world_description;
  expectGoals(o);
}

TEST(MapKinds, OctoMapWithATwoVoxelFloorBelowZeroAndFreeSpaceUnderIt) {
  const std::string bt = octoMap("floor2.bt", -0.3, 2, true, everywhere);
  const Outcome o = chase("floor2", "source = octomap\npath = " + bt, route(-0.1));
  expectGoals(o);
}

TEST(MapKinds, PointCloudWithAThreeVoxelFloorAtAnOddHeight) {
  // Three layers of points at z = 0.37, 0.47, 0.57 m (off the voxel centres), no space below.
  std::ostringstream xyz;
  const int n = static_cast<int>(std::lround(2 * kHalfSide / kVoxel));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double x = -kHalfSide + i * kVoxel, y = -kHalfSide + j * kVoxel;
      for (double z : {0.37, 0.47, 0.57}) xyz << x << ' ' << y << ' ' << z << '\n';
      if (inPillar(x, y))
        for (double z = 0.67; z < 0.57 + kPillarHeight; z += kVoxel)
          xyz << x << ' ' << y << ' ' << z << '\n';
    }
  const std::string cloud = write("floor3.xyz", xyz.str());
  const Outcome o = chase("floor3", "source = points\npath = " + cloud, route(0.57));
  EXPECT_FALSE(o.scenario.world_description.find("extruded") != std::string::npos);
  expectGoals(o);
}

TEST(MapKinds, OctoMapWithMuchUnknownSpace) {
  // Seen only within 3.5 m of the target's route: most of the map (and the pillars' far sides)
  // is unknown, which the collision field counts as occupied inside the content.
  const auto near_route = [](double x, double y) {
    const double d1 = std::hypot(x - std::clamp(x, -3.5, 3.0), y + 3);  // first leg
    const double d2 = std::hypot(x - 3, y - std::clamp(y, -3.0, 2.0));  // second leg
    return std::min(d1, d2) < 3.5;
  };
  const std::string bt = octoMap("unknown.bt", 0.0, 1, false, near_route);
  const Outcome o = chase("unknown", "source = octomap\npath = " + bt, route(0.1));
  // The unknown space inside the content is an obstacle for clearance.
  const OccupancyGrid& grid = o.scenario.collision_grid;
  EXPECT_EQ(grid.cellAt({-5, 4, 1}), OccupancyGrid::kOccupied);
  EXPECT_EQ(grid.cellAt({0, -3, 1}), OccupancyGrid::kFree);
  expectGoals(o);
}

// ------------------------------------------------------------------ primitive worlds

std::string pillarsIni() {
  std::ostringstream os;
  int i = 0;
  for (const auto& p : kPillars)
    os << "[pillar" << i++ << "]\ntype = box\ncenter = " << p.x << ' ' << p.y
       << "\nsize = 1 1\nheight = " << kPillarHeight << "\n";
  return os.str();
}

TEST(MapKinds, SteppedGround) {
  // Ground at z = 0 west of x = 0 and, solid down to the same base, at z = 0.2 m east of it; the
  // pillars stand on the lower part and on the upper part; the target climbs the step.
  const std::string world =
      write("stepped_world.ini",
            "[low]\ntype = ground\nmin = -6 -6\nmax = 0 6\nz = 0\n[high]\ntype = ground\n"
            "min = 0 -6\nmax = 6 6\nz = 0.2\nthickness = 0.4\n" +
                pillarsIni());
  const Outcome o = chase("stepped", "source = primitives\npath = " + world,
                          "-3.5 -3 0; -0.2 -3 0; 0.2 -3 0.2; 3 -3 0.2; 3 2 0.2");
  expectGoals(o);
}

TEST(MapKinds, NoFloorAtAll) {
  // Buildings on nothing: the world's bounds reach the ground, which is not in the map.
  const std::string world =
      write("no_floor_world.ini", "[bounds]\nmin = -6 -6 0\nmax = 6 6 4\n" + pillarsIni());
  const Outcome o = chase("no_floor", "source = primitives\npath = " + world, route(0.0));
  expectGoals(o);
}

TEST(MapKinds, BoundsTenTimesTheContent) {
  // 12 m x 12 m x 2.7 m of content in bounds of 120 m x 120 m x 27 m.
  const std::string world =
      write("tenfold_world.ini",
            "[bounds]\nmin = -60 -60 -0.2\nmax = 60 60 27\n[ground]\ntype = ground\n"
            "min = -6 -6\nmax = 6 6\n" +
                pillarsIni());
  const Outcome o = chase("tenfold", "source = primitives\npath = " + world, route(0.0));
  const GridGeometry& g = o.scenario.collision_grid.geometry();
  EXPECT_LT(g.max().x - g.min.x, 20.0);  // the content and the reach, not the 120 m bounds
  EXPECT_LT(g.max().z, 10.0);
  expectGoals(o);
}

// ------------------------------------------------------------------ 2D maps

/// A room with walls at |x|, |y| = 6 m (0.1 m thick) and the pillars, free inside, unknown
/// outside, at 0.05 m.
mrpt::maps::COccupancyGridMap2D roomGrid() {
  mrpt::maps::COccupancyGridMap2D grid(-6.5f, 6.5f, -6.5f, 6.5f, 0.05f);
  for (unsigned j = 0; j < grid.getSizeY(); ++j)
    for (unsigned i = 0; i < grid.getSizeX(); ++i) {
      const double x = grid.idx2x(i), y = grid.idx2y(j);
      const double edge = std::max(std::fabs(x), std::fabs(y));
      grid.setCell(i, j,
                   edge > kHalfSide + 0.1               ? 0.5f
                   : edge > kHalfSide || inPillar(x, y) ? 0.0f
                                                        : 1.0f);
    }
  return grid;
}

/// 2D laser scans of the room (360 deg, 720 rays, at 0.3 m) from seven poses, as a simplemap.
mrpt::maps::CSimpleMap roomScans() {
  const auto grid = roomGrid();
  mrpt::maps::CSimpleMap sm;
  for (const auto& [x, y] : {std::pair{-4.0, -3.0},
                             {0.0, -3.0},
                             {3.0, -3.0},
                             {3.0, 0.0},
                             {3.0, 2.5},
                             {-3.0, 2.5},
                             {0.0, 3.0}}) {
    auto scan = mrpt::obs::CObservation2DRangeScan::Create();
    scan->aperture = static_cast<float>(2 * M_PI);
    scan->maxRange = 20;
    scan->sensorPose = mrpt::poses::CPose3D(0, 0, 0.3, 0, 0, 0);
    grid.laserScanSimulator(*scan, mrpt::poses::CPose2D(x, y, 0), 0.5f, 720);
    auto sf = mrpt::obs::CSensoryFrame::Create();
    sf->insert(scan);
    sm.insert(mrpt::poses::CPose3DPDFGaussian::Create(mrpt::poses::CPose3D(x, y, 0, 0, 0, 0)), sf);
  }
  return sm;
}

/// Writes an MRPT object as a gzipped file (a .gridmap.gz or .simplemap.gz) and returns its path.
template <typename T>
std::string writeGz(const std::string& name, const T& object) {
  const std::string path = (dir() / name).string();
  mrpt::io::CFileGZOutputStream f(path);
  auto ar = mrpt::serialization::archiveFrom(f);
  ar << object;
  return path;
}

TEST(MapKinds, GridMap2D) {
  const std::string path = writeGz("room.gridmap.gz", roomGrid());
  const Outcome o = chase("gridmap", "source = gridmap\npath = " + path, route(0.0));
  EXPECT_NE(o.scenario.world_description.find("note: a 2D map, extruded"), std::string::npos);
  expectGoals(o);
}

TEST(MapKinds, SimpleMapOf2DLaserScans) {
  const std::string path = writeGz("room.simplemap.gz", roomScans());
  const Outcome o = chase("simplemap2d", "source = simplemap\npath = " + path, route(0.0));
  EXPECT_NE(o.scenario.world_description.find("note: a 2D map"), std::string::npos)
      << o.scenario.world_description;
  EXPECT_NE(o.scenario.world_description.find("extruded to walls from z = 0 to 2.5 m"),
            std::string::npos)
      << o.scenario.world_description;
  expectGoals(o);
}

TEST(MapKinds, PointMap2DAsXYText) {
  mrpt::maps::CSimplePointsMap points;
  points.loadFromSimpleMap(roomScans());
  const std::string path = (dir() / "room_2d.txt").string();
  ASSERT_TRUE(points.save2D_to_text_file(path));
  const Outcome o = chase("points2d", "source = points\npath = " + path, route(0.0));
  EXPECT_NE(o.scenario.world_description.find("note: a 2D map"), std::string::npos)
      << o.scenario.world_description;
  expectGoals(o);
}

}  // namespace
}  // namespace cinechaser
