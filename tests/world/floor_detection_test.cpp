// detectFloor / removeFloor and ignore_below_z on maps built here: floors 1-3 voxels thick at
// several heights, with and without free space below, stepped ground, walls and bridges on a
// floor, and no floor at all.
#include <cinechaser/world/FloorDetection.h>
#include <cinechaser/world/WorldMap.h>
#include <gtest/gtest.h>
#include <mrpt/config/CConfigFileMemory.h>
#include <mrpt/maps/CSimplePointsMap.h>

#include <cmath>

namespace cinechaser {
namespace {

constexpr double kRes = 0.1;
constexpr double kMaxThickness = 0.5;
constexpr int kN = 20;  // cells per horizontal axis
constexpr int kNz = 30;

OccupancyGrid emptyGrid(double z0) {
  GridGeometry g;
  g.min = {0, 0, z0};
  g.resolution = kRes;
  g.nx = g.ny = kN;
  g.nz = kNz;
  return OccupancyGrid(g, OccupancyGrid::kFree);
}

void fillLayers(OccupancyGrid& grid, int i0, int i1, int k0, int k1) {
  for (int j = 0; j < kN; ++j)
    for (int i = i0; i < i1; ++i)
      for (int k = k0; k < k1; ++k) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
}

int occupiedInLayers(const OccupancyGrid& grid, int k0, int k1) {
  int n = 0;
  for (int k = k0; k < k1; ++k)
    for (int j = 0; j < kN; ++j)
      for (int i = 0; i < kN; ++i) n += grid.occupied(i, j, k);
  return n;
}

struct FloorCase {
  int thickness;  // voxels
  int offset;     // layers of free space below the floor
  double z0;      // [m] grid origin
};

class FloorThicknessOffset : public ::testing::TestWithParam<FloorCase> {};

TEST_P(FloorThicknessOffset, FloorFoundAndRemovedWallKept) {
  const FloorCase c = GetParam();
  OccupancyGrid grid = emptyGrid(c.z0);
  fillLayers(grid, 0, kN, c.offset, c.offset + c.thickness);
  fillLayers(grid, 5, 7, c.offset, kNz - 5);  // a wall standing on the floor
  const FloorDetection f = detectFloor(grid, kMaxThickness);
  ASSERT_TRUE(f.found) << f.description();
  EXPECT_EQ(f.floor_columns, static_cast<std::size_t>((kN - 2) * kN));
  EXPECT_NEAR(f.min_top_z, c.z0 + (c.offset + c.thickness) * kRes, 1e-9);
  EXPECT_NEAR(f.max_top_z, f.min_top_z, 1e-9);
  removeFloor(grid, f);
  EXPECT_EQ(occupiedInLayers(grid, 0, c.offset + c.thickness), 2 * kN * c.thickness)
      << "only the wall's columns keep their floor";
  EXPECT_EQ(occupiedInLayers(grid, c.offset + c.thickness, kNz),
            2 * kN * (kNz - 5 - c.offset - c.thickness));
}

INSTANTIATE_TEST_SUITE_P(Floors, FloorThicknessOffset,
                         ::testing::Values(FloorCase{1, 0, 0.0}, FloorCase{2, 0, -0.2},
                                           FloorCase{3, 0, 0.0}, FloorCase{1, 4, -0.4},
                                           FloorCase{2, 3, 0.37}, FloorCase{3, 7, -1.05}));

TEST(FloorDetection, SteppedGroundEachStepRemoved) {
  OccupancyGrid grid = emptyGrid(0);
  fillLayers(grid, 0, 7, 0, 2);    // low ground
  fillLayers(grid, 7, 14, 4, 6);   // a step 0.4 m up, free space below it
  fillLayers(grid, 14, kN, 8, 9);  // a higher, thinner step
  const FloorDetection f = detectFloor(grid, kMaxThickness);
  ASSERT_TRUE(f.found);
  EXPECT_NEAR(f.min_top_z, 0.2, 1e-9);
  EXPECT_NEAR(f.max_top_z, 0.9, 1e-9);
  removeFloor(grid, f);
  EXPECT_EQ(grid.countOccupied(), 0u);
}

TEST(FloorDetection, BridgeAboveTheFloorKept) {
  OccupancyGrid grid = emptyGrid(0);
  fillLayers(grid, 0, kN, 0, 1);
  fillLayers(grid, 8, 12, 15, 17);  // a skybridge 1.5 m up
  const FloorDetection f = detectFloor(grid, kMaxThickness);
  ASSERT_TRUE(f.found);
  removeFloor(grid, f);
  EXPECT_EQ(occupiedInLayers(grid, 0, 1), 0);
  EXPECT_EQ(occupiedInLayers(grid, 15, 17), 4 * kN * 2);
}

TEST(FloorDetection, NoFloorNothingRemoved) {
  OccupancyGrid grid = emptyGrid(0);
  fillLayers(grid, 2, 6, 0, 20);  // buildings standing on nothing
  fillLayers(grid, 12, 16, 0, 25);
  const FloorDetection f = detectFloor(grid, kMaxThickness);
  EXPECT_FALSE(f.found) << f.description();
  const std::size_t before = grid.countOccupied();
  EXPECT_EQ(removeFloor(grid, f), 0u);
  EXPECT_EQ(grid.countOccupied(), before);
  EXPECT_FALSE(detectFloor(emptyGrid(0), kMaxThickness).found);  // an empty map
}

TEST(FloorDetection, FewThinColumnsAreNoFloor) {
  OccupancyGrid grid = emptyGrid(0);
  fillLayers(grid, 0, 16, 0, 20);  // tall content over most columns
  fillLayers(grid, 16, 17, 3, 4);  // one thin ledge: 1/20 of the columns
  EXPECT_FALSE(detectFloor(grid, kMaxThickness).found);
}

// The floors of OctoMaps made elsewhere: one voxel layer from 0 to 0.1 m, centres at z = 0.05.
mrpt::maps::CSimplePointsMap floorCloud(double floor_z) {
  mrpt::maps::CSimplePointsMap pts;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) pts.insertPoint(i * kRes + 0.05, j * kRes + 0.05, floor_z);
  for (int k = 0; k < 15; ++k) pts.insertPoint(1.05, 1.05, 0.15 + k * kRes);  // a post
  return pts;
}

RasterOptions boxRegion() {
  RasterOptions o;
  o.resolution = kRes;
  o.region = RasterOptions::Region::kBox;
  o.region_min = {0, 0, -0.5};
  o.region_max = {2, 2, 2};
  return o;
}

TEST(IgnoreBelowZ, ComparedAgainstVoxelExtentsNotCentres) {
  const WorldMap map = WorldMap::fromPointCloud(floorCloud(0.05));
  RasterOptions o = boxRegion();
  const OccupancyGrid kept = map.rasterize(o);
  EXPECT_EQ(kept.cellAt({0.55, 0.55, 0.05}), OccupancyGrid::kOccupied);
  o.ignore_below_z = 0.05;  // below the floor voxel's centre, above its lower face
  const OccupancyGrid cut = map.rasterize(o);
  EXPECT_EQ(cut.cellAt({0.55, 0.55, 0.05}), OccupancyGrid::kFree);
  EXPECT_EQ(cut.cellAt({1.05, 1.05, 0.15}), OccupancyGrid::kOccupied);  // the post's first voxel
  o.ignore_below_z = 0.0;  // at the floor's lower face: nothing of the floor reaches below
  EXPECT_EQ(map.rasterize(o).cellAt({0.55, 0.55, 0.05}), OccupancyGrid::kOccupied);
}

TEST(IgnoreBelowZ, AutoRemovesTheFloorAndKeepsThePost) {
  for (const double floor_z : {0.05, 0.45, -0.35}) {
    const WorldMap map = WorldMap::fromPointCloud(floorCloud(floor_z));
    RasterOptions o = boxRegion();
    o.floor_auto = true;
    FloorDetection f;
    const OccupancyGrid g = map.rasterize(o, &f);
    ASSERT_TRUE(f.found) << floor_z;
    EXPECT_EQ(g.cellAt({0.55, 0.55, floor_z}), OccupancyGrid::kFree) << floor_z;
    EXPECT_EQ(g.cellAt({1.05, 1.05, 1.05}), OccupancyGrid::kOccupied) << floor_z;
  }
}

TEST(IgnoreBelowZ, AutoIsTheVisibilityDefaultAndRoundTrips) {
  EXPECT_FALSE(RasterOptions().floor_auto);
  EXPECT_TRUE(RasterOptions::visibilityDefaults().floor_auto);
  EXPECT_TRUE(RasterOptions::defaultsFor("world.visibility").floor_auto);
  EXPECT_FALSE(RasterOptions::defaultsFor("world.collision").floor_auto);
  mrpt::config::CConfigFileMemory saved;
  RasterOptions::visibilityDefaults().saveToConfigFile(saved, "v");
  mrpt::config::CConfigFileMemory cfg(saved.getContent());  // as read back from a file
  EXPECT_EQ(cfg.read_string("v", "ignore_below_z", ""), "auto");
  RasterOptions back;
  back.loadFromConfigFile(cfg, "v");
  EXPECT_TRUE(back.floor_auto);
  cfg.write("v", "ignore_below_z", "0.12");
  back.loadFromConfigFile(cfg, "v");
  EXPECT_FALSE(back.floor_auto);
  EXPECT_DOUBLE_EQ(back.ignore_below_z, 0.12);
}

}  // namespace
}  // namespace cinechaser
