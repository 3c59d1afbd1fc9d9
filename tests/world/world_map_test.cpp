// WorldMap: OctoMap .bt, MRPT point clouds and simplemaps rasterised into OccupancyGrid,
// checked cell by cell against independent references; bad files give clear errors.
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/MapSourceOptions.h>
#include <cinechaser/world/WorldMap.h>
#include <gtest/gtest.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/maps/COctoMap.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>
#include <mrpt/serialization/CArchive.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <set>

#include "ScratchFiles.h"

namespace cinechaser {
namespace {

namespace fs = std::filesystem;
using Cell = OccupancyGrid::Cell;

constexpr double kLeaf = 0.1;       // [m] leaf size of the synthetic octree
constexpr double kBoundsTol = 0.5;  // [m] geb079 bounds vs its README

const std::string kGeb079 = std::string(CINECHASER_SHARED_DATA_DIR) + "/geb079.bt";

fs::path tempDir() { return test::scratchDir("cinechaser_world_map_test"); }

std::string readBytes(const std::string& path) { return test::readBytes(path); }

std::string writeFile(const std::string& name, const std::string& bytes) {
  return test::writeBytes(tempDir(), name, bytes);
}

/// A small octree: scattered free and occupied voxels plus a pruned 0.8 m occupied cube.
octomap::OcTree makeTree() {
  octomap::OcTree tree(kLeaf);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 400; ++n) {
    const octomap::point3d p(u(rng), u(rng), 0.5 * u(rng));
    tree.updateNode(p, n % 3 == 0);  // one third occupied
  }
  for (int i = 0; i < 8; ++i)  // an aligned 8x8x8 block: pruned into one leaf of 0.8 m
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k)
        tree.updateNode(octomap::point3d(1.65f + i * kLeaf, 0.05f + j * kLeaf, 0.05f + k * kLeaf),
                        true);
  tree.updateInnerOccupancy();
  tree.prune();
  return tree;
}

std::string writeTree(const octomap::OcTree& tree, const std::string& name) {
  const std::string p = (tempDir() / name).string();
  EXPECT_TRUE(const_cast<octomap::OcTree&>(tree).writeBinary(p));
  return p;
}

Cell treeState(const octomap::OcTree& tree, const mrpt::math::TPoint3D& p) {
  const octomap::OcTreeNode* n = tree.search(p.x, p.y, p.z);
  if (!n) return OccupancyGrid::kUnknown;
  return tree.isNodeOccupied(n) ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
}

template <typename F>
void expectThrowsWith(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception";
  } catch (const std::exception& e) {
    for (const auto& s : parts)
      EXPECT_NE(std::string(e.what()).find(s), std::string::npos)
          << "'" << s << "' not in: " << e.what();
  }
}

// ------------------------------------------------------------------ OctoMap

TEST(WorldMapOctoMap, NativeResolutionMatchesTreeCellByCell) {
  const auto tree = makeTree();
  const WorldMap map = WorldMap::loadOctoMap(writeTree(tree, "small.bt"));
  EXPECT_EQ(map.source(), WorldMap::Source::kOctoMap);
  EXPECT_DOUBLE_EQ(map.nativeResolution(), kLeaf);
  RasterOptions o;
  o.resolution = kLeaf;
  const OccupancyGrid grid = map.rasterize(o);
  const auto& g = grid.geometry();
  ASSERT_FALSE(g.empty());
  std::size_t occupied = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        ASSERT_EQ(grid.cell(i, j, k), treeState(tree, g.cellCenter(i, j, k)))
            << i << " " << j << " " << k;
        occupied += grid.occupied(i, j, k);
      }
  EXPECT_GE(occupied, 512u);  // the pruned block alone
}

TEST(WorldMapOctoMap, CoarserGridIsOccupiedWhereAnyLeafIs) {
  const auto tree = makeTree();
  const WorldMap map = WorldMap::loadOctoMap(writeTree(tree, "small2.bt"));
  RasterOptions o;
  o.resolution = 2 * kLeaf;
  const OccupancyGrid grid = map.rasterize(o);
  const auto& g = grid.geometry();
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        // Reference: the 8 leaves of the coarse cell; occupied wins, then free, then unknown.
        Cell expected = OccupancyGrid::kUnknown;
        const auto c = g.cellCenter(i, j, k);
        for (int s = 0; s < 8; ++s) {
          const mrpt::math::TPoint3D q{c.x + ((s & 1) ? 0.5 : -0.5) * kLeaf,
                                       c.y + ((s & 2) ? 0.5 : -0.5) * kLeaf,
                                       c.z + ((s & 4) ? 0.5 : -0.5) * kLeaf};
          const Cell t = treeState(tree, q);
          if (t == OccupancyGrid::kOccupied) expected = t;
          if (t == OccupancyGrid::kFree && expected == OccupancyGrid::kUnknown) expected = t;
        }
        ASSERT_EQ(grid.cell(i, j, k), expected) << i << " " << j << " " << k;
      }
}

TEST(WorldMapOctoMap, UnknownAndFloorOptions) {
  const auto tree = makeTree();
  const WorldMap map = WorldMap::loadOctoMap(writeTree(tree, "small3.bt"));
  RasterOptions plain;
  plain.resolution = kLeaf;
  RasterOptions unknown_occ = plain;
  unknown_occ.unknown_is_occupied = true;
  RasterOptions no_floor = plain;
  no_floor.ignore_below_z = 0.2;
  const auto a = map.rasterize(plain), b = map.rasterize(unknown_occ), c = map.rasterize(no_floor);
  const auto& g = a.geometry();
  std::size_t unknown = 0;
  for (std::size_t idx = 0; idx < g.size(); ++idx) {
    const Cell ca = a.cellAtIndex(idx);
    unknown += ca == OccupancyGrid::kUnknown;
    EXPECT_EQ(b.cellAtIndex(idx), ca == OccupancyGrid::kUnknown ? OccupancyGrid::kOccupied : ca);
    const int k = static_cast<int>(idx / (static_cast<std::size_t>(g.nx) * g.ny));
    // A voxel is freed when its lower face lies below the height.
    EXPECT_EQ(c.cellAtIndex(idx),
              g.min.z + k * g.resolution < 0.2 - 1e-9 ? OccupancyGrid::kFree : ca);
  }
  EXPECT_GT(unknown, 0u);
}

TEST(WorldMapOctoMap, RegionBoxCropsTheSameCells) {
  const auto tree = makeTree();
  const WorldMap map = WorldMap::loadOctoMap(writeTree(tree, "small4.bt"));
  RasterOptions full;
  full.resolution = kLeaf;
  RasterOptions box = full;
  box.region = RasterOptions::Region::kBox;
  box.region_min = {-0.33, -0.27, -0.2};  // snapped outwards to -0.4 -0.3 -0.2
  box.region_max = {0.71, 0.5, 0.31};     // snapped outwards to 0.8 0.5 0.4
  const auto a = map.rasterize(full), b = map.rasterize(box);
  const auto& gb = b.geometry();
  EXPECT_NEAR(gb.min.x, -0.4, 1e-9);
  EXPECT_NEAR(gb.min.y, -0.3, 1e-9);
  EXPECT_EQ(gb.nx, 12);
  EXPECT_EQ(gb.ny, 8);
  EXPECT_EQ(gb.nz, 6);
  for (int k = 0; k < gb.nz; ++k)
    for (int j = 0; j < gb.ny; ++j)
      for (int i = 0; i < gb.nx; ++i) ASSERT_EQ(b.cell(i, j, k), a.cellAt(gb.cellCenter(i, j, k)));
}

TEST(WorldMapOctoMap, Geb079LoadsSilentlyWithItsBounds) {
  if (!fs::exists(kGeb079)) GTEST_SKIP() << "missing " << kGeb079;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  const WorldMap map = WorldMap::loadOctoMap(kGeb079);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_DOUBLE_EQ(map.nativeResolution(), 0.08);
  const auto b = map.bounds();
  EXPECT_NEAR(b.min.x, -8.0, kBoundsTol);
  EXPECT_NEAR(b.max.x, 31.0, kBoundsTol);
  EXPECT_NEAR(b.min.y, -7.5, kBoundsTol);
  EXPECT_NEAR(b.max.y, 7.4, kBoundsTol);
  EXPECT_NEAR(b.min.z, -0.3, kBoundsTol);
  EXPECT_NEAR(b.max.z, 2.8, kBoundsTol);

  // At the native resolution the occupied cells are exactly the occupied max-depth voxels.
  octomap::OcTree ref(0.08);
  ASSERT_TRUE(ref.readBinary(kGeb079));
  std::size_t expected = 0;
  for (auto it = ref.begin_leafs(); it != ref.end_leafs(); ++it)
    if (ref.isNodeOccupied(*it)) expected += std::pow(1u << (16 - it.getDepth()), 3);
  RasterOptions o;
  o.resolution = 0.08;
  EXPECT_EQ(map.rasterize(o).countOccupied(), expected);
}

TEST(WorldMapOctoMap, MissingFileNamesIt) {
  const std::string p = (tempDir() / "no_such_map.bt").string();
  expectThrowsWith([&] { WorldMap::loadOctoMap(p); }, {p, "does not exist"});
  expectThrowsWith([&] { WorldMap::loadOctoMap(tempDir().string()); }, {"not a regular file"});
}

TEST(WorldMapOctoMap, TruncatedFilesAreDetected) {
  if (!fs::exists(kGeb079)) GTEST_SKIP() << "missing " << kGeb079;
  const std::string bytes = readBytes(kGeb079);
  const std::size_t data = bytes.find("data\n") + 5;
  for (std::size_t cut : {std::size_t{40}, data - 3, data, data + 1, data + 1000, bytes.size() / 2,
                          bytes.size() - 1}) {
    const std::string p = writeFile("cut_" + std::to_string(cut) + ".bt", bytes.substr(0, cut));
    expectThrowsWith([&] { WorldMap::loadOctoMap(p); }, {p, "truncated"});
  }
}

/// Every cell of `a` equals the cell of `b` (same geometry).
void expectSameGrid(const OccupancyGrid& a, const OccupancyGrid& b) {
  const auto& g = a.geometry();
  ASSERT_EQ(g.nx, b.geometry().nx);
  ASSERT_EQ(g.ny, b.geometry().ny);
  ASSERT_EQ(g.nz, b.geometry().nz);
  EXPECT_EQ(g.min, b.geometry().min);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        ASSERT_EQ(a.cell(i, j, k), b.cell(i, j, k)) << i << " " << j << " " << k;
}

TEST(WorldMapOctoMap, InMemoryOctoMapGivesTheGridOfItsSavedFile) {
  // Two identical MRPT octomaps with log-odds leaves (not yet maximum likelihood): scattered
  // voxel updates, repeated ones near the threshold, rays, and an aligned block that prunes.
  auto makeOctoMap = [] {
    mrpt::maps::COctoMap octo(kLeaf);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int n = 0; n < 400; ++n) octo.updateVoxel(u(rng), u(rng), 0.5 * u(rng), n % 3 == 0);
    for (int n = 0; n < 50; ++n) octo.updateVoxel(-0.55, 0.45, 0.05, n % 2 == 0);
    for (int n = 0; n < 20; ++n) octo.insertRay(2.0f, 0.1f * n - 1.0f, 0.3f, -1.5f, 0.0f, 0.3f);
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 8; ++j)
        for (int k = 0; k < 8; ++k)
          octo.updateVoxel(1.65 + i * kLeaf, 0.05 + j * kLeaf, 0.05 + k * kLeaf, true);
    return octo;
  };
  const WorldMap in_memory = WorldMap::fromOctoMap(makeOctoMap(), "test octree");
  const std::string prefix = (tempDir() / "in_memory").string();
  makeOctoMap().saveMetricMapRepresentationToFile(prefix);
  const WorldMap from_file = WorldMap::loadOctoMap(prefix + "_binary.bt");
  EXPECT_EQ(in_memory.source(), WorldMap::Source::kOctoMap);
  EXPECT_DOUBLE_EQ(in_memory.nativeResolution(), from_file.nativeResolution());
  EXPECT_EQ(in_memory.bounds().min, from_file.bounds().min);
  EXPECT_EQ(in_memory.bounds().max, from_file.bounds().max);
  EXPECT_EQ(in_memory.description().rfind("test octree (OcTree, ", 0), 0u)
      << in_memory.description();
  for (const double res : {kLeaf, 2 * kLeaf, 0.25}) {
    for (const bool unknown_is_occupied : {false, true}) {
      SCOPED_TRACE(std::to_string(res) +
                   (unknown_is_occupied ? " unknown occupied" : " unknown kept"));
      RasterOptions o;
      o.resolution = res;
      o.unknown_is_occupied = unknown_is_occupied;
      const OccupancyGrid grid = in_memory.rasterize(o);
      EXPECT_GT(grid.countOccupied(), 0u);
      expectSameGrid(grid, from_file.rasterize(o));
    }
  }
}

TEST(WorldMapOctoMap, EmptyInMemoryOctoMapIsRejected) {
  const mrpt::maps::COctoMap octo(kLeaf);
  expectThrowsWith([&] { WorldMap::fromOctoMap(octo, "empty octree"); },
                   {"empty octree", "empty tree"});
}

TEST(WorldMapOctoMap, NonOcTreeFilesAreRejected) {
  expectThrowsWith([&] { WorldMap::loadOctoMap(writeFile("empty.bt", "")); },
                   {"empty.bt", "empty"});
  expectThrowsWith([&] { WorldMap::loadOctoMap(writeFile("text.bt", "hello world\n1 2 3\n")); },
                   {"text.bt", "not an OctoMap binary OcTree"});
  expectThrowsWith(
      [&] { WorldMap::loadOctoMap(writeFile("full.bt", "# Octomap OcTree file\nid OcTree\n")); },
      {"full.bt", ".ot"});
  const auto tree = makeTree();
  std::string bytes = readBytes(writeTree(tree, "good.bt"));
  std::string color = bytes;
  color.replace(color.find("id OcTree"), 9, "id ColorOcTree");
  expectThrowsWith([&] { WorldMap::loadOctoMap(writeFile("color.bt", color)); },
                   {"color.bt", "'ColorOcTree'"});
  std::string longer = bytes + "xx";
  expectThrowsWith([&] { WorldMap::loadOctoMap(writeFile("longer.bt", longer)); },
                   {"longer.bt", "2 unexpected bytes"});
  std::string wrong_size = bytes;
  const auto s = wrong_size.find("size ") + 5;
  wrong_size.insert(s, "1");  // "size 1NNN": more nodes than the data holds
  expectThrowsWith([&] { WorldMap::loadOctoMap(writeFile("size.bt", wrong_size)); },
                   {"size.bt", "nodes"});
  std::string bad_res = bytes;
  bad_res.replace(bad_res.find("res "), 4, "res -");
  expectThrowsWith([&] { WorldMap::loadOctoMap(writeFile("res.bt", bad_res)); },
                   {"res.bt", "resolution"});
}

// ------------------------------------------------------------------ point clouds

mrpt::maps::CSimplePointsMap somePoints() {
  mrpt::maps::CSimplePointsMap pts;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  for (int n = 0; n < 300; ++n) pts.insertPoint(u(rng), u(rng), 0.5f * u(rng));
  return pts;
}

void expectOccupiedExactlyAtPoints(const OccupancyGrid& grid, const mrpt::maps::CPointsMap& pts) {
  const auto& g = grid.geometry();
  std::set<std::size_t> cells;
  for (std::size_t n = 0; n < pts.size(); ++n) {
    double x, y, z;
    pts.getPoint(n, x, y, z);
    const int i = static_cast<int>(std::floor((x - g.min.x) / g.resolution));
    const int j = static_cast<int>(std::floor((y - g.min.y) / g.resolution));
    const int k = static_cast<int>(std::floor((z - g.min.z) / g.resolution));
    ASSERT_TRUE(g.validCell(i, j, k));
    cells.insert(g.index(i, j, k));
  }
  EXPECT_EQ(grid.countOccupied(), cells.size());
  for (std::size_t c : cells) EXPECT_EQ(grid.cellAtIndex(c), OccupancyGrid::kOccupied);
}

TEST(WorldMapPoints, PointCellsAreOccupiedTheRestFree) {
  const auto pts = somePoints();
  const WorldMap map = WorldMap::fromPointCloud(pts);
  EXPECT_EQ(map.source(), WorldMap::Source::kPointCloud);
  RasterOptions o;
  o.resolution = 0.2;
  const auto grid = map.rasterize(o);
  expectOccupiedExactlyAtPoints(grid, pts);
  for (std::size_t idx = 0; idx < grid.geometry().size(); ++idx)
    EXPECT_NE(grid.cellAtIndex(idx), OccupancyGrid::kUnknown);  // the grid is the cloud's box
}

TEST(WorldMapPoints, TextFileRoundTrip) {
  const auto pts = somePoints();
  const std::string p = (tempDir() / "cloud.txt").string();
  ASSERT_TRUE(pts.save3D_to_text_file(p));
  const WorldMap map = WorldMap::loadPointCloud(p);
  RasterOptions o;
  o.resolution = 0.2;
  EXPECT_EQ(map.rasterize(o).data(), WorldMap::fromPointCloud(pts).rasterize(o).data());
  EXPECT_NE(map.description().find("300 points"), std::string::npos) << map.description();
}

TEST(WorldMapPoints, BadTextFilesNameTheFile) {
  const std::string missing = (tempDir() / "nope.txt").string();
  expectThrowsWith([&] { WorldMap::loadPointCloud(missing); }, {missing, "does not exist"});
  const std::string bad = writeFile("bad.txt", "1 2 3\n4 five 6\n");
  expectThrowsWith([&] { WorldMap::loadPointCloud(bad); }, {bad});
  const std::string empty = writeFile("empty.txt", "");
  expectThrowsWith([&] { WorldMap::loadPointCloud(empty); }, {empty});
}

// ------------------------------------------------------------------ 2D point maps and simplemaps

/// The walls of a 4 m x 3 m room as points at the scanner's height z (every 0.05 m).
mrpt::maps::CSimplePointsMap flatRoom(double z) {
  mrpt::maps::CSimplePointsMap pts;
  for (int i = 0; i <= 80; ++i) {
    pts.insertPoint(-2 + 0.05 * i, -1.5, z);
    pts.insertPoint(-2 + 0.05 * i, 1.5, z);
  }
  for (int j = 0; j <= 60; ++j) {
    pts.insertPoint(-2, -1.5 + 0.05 * j, z);
    pts.insertPoint(2, -1.5 + 0.05 * j, z);
  }
  return pts;
}

/// Brute force of the extrusion rule: a voxel is occupied when a point's cell lies in its
/// column and its centre lies in [z0, z1]; free when its centre lies in the points' box in x, y
/// and in [z0, z1]; else unknown.
void expectExtruded(const OccupancyGrid& grid, const mrpt::maps::CPointsMap& pts, double z0,
                    double z1) {
  const auto& g = grid.geometry();
  std::set<std::pair<int, int>> columns;
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (std::size_t n = 0; n < pts.size(); ++n) {
    double x, y, z;
    pts.getPoint(n, x, y, z);
    const auto c = g.cellOf({x, y, g.min.z});
    columns.insert({c[0], c[1]});
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  std::size_t occupied = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        const bool in_height = c.z >= z0 && c.z <= z1;
        const Cell expected = in_height && columns.count({i, j}) ? OccupancyGrid::kOccupied
                              : in_height && c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1
                                  ? OccupancyGrid::kFree
                                  : OccupancyGrid::kUnknown;
        ASSERT_EQ(grid.cell(i, j, k), expected) << c.asString();
        occupied += expected == OccupancyGrid::kOccupied;
      }
  EXPECT_GT(occupied, 1000u);
}

constexpr double kTol = 1e-9;  // [m] bounds set from the options
constexpr PointExtrusion kAutoExtrusion{MapSourceOptions::Extrude::kAuto, 0.0, 2.5};

TEST(WorldMapPoints2D, FlatPointsAreExtrudedToWallsWithANote) {
  const auto pts = flatRoom(0.3);
  const WorldMap map = WorldMap::fromPointCloud(pts, "room", kAutoExtrusion);
  EXPECT_TRUE(map.extruded());
  EXPECT_NE(map.description().find("note: a 2D map (its points lie within 0.00 m in z, at z = "
                                   "0.30), extruded to walls from z = 0 to 2.5 m"),
            std::string::npos)
      << map.description();
  EXPECT_NEAR(map.bounds().min.z, 0, kTol);
  EXPECT_NEAR(map.bounds().max.z, 2.5, kTol);
  mrpt::math::TBoundingBox content;
  ASSERT_TRUE(map.contentBounds(content));
  EXPECT_NEAR(content.max.z, 2.5, kTol);
  // A grid reaching beyond the room and above the walls: unknown there.
  RasterOptions o;
  o.region = RasterOptions::Region::kBox;
  o.region_min = {-3, -2.5, -0.5};
  o.region_max = {3, 2.5, 3.5};
  expectExtruded(map.rasterize(o), pts, 0, 2.5);
  // Another base and height.
  const WorldMap high =
      WorldMap::fromPointCloud(pts, "room", {MapSourceOptions::Extrude::kAuto, -0.2, 1.0});
  expectExtruded(high.rasterize(o), pts, -0.2, 0.8);
  // Not extruded: a slab, as read.
  const WorldMap slab =
      WorldMap::fromPointCloud(pts, "room", {MapSourceOptions::Extrude::kNever, 0, 2.5});
  EXPECT_FALSE(slab.extruded());
  EXPECT_EQ(slab.description().find("extruded"), std::string::npos);
  const OccupancyGrid flat = slab.rasterize(o);
  const int layer = flat.geometry().cellOf({0, 0, 0.3})[2];
  std::size_t in_layer = 0;
  for (int j = 0; j < flat.geometry().ny; ++j)
    for (int i = 0; i < flat.geometry().nx; ++i) in_layer += flat.occupied(i, j, layer);
  EXPECT_GT(in_layer, 100u);
  EXPECT_EQ(flat.countOccupied(), in_layer);  // one layer only
}

TEST(WorldMapPoints2D, OnlyFlatPointsAreExtrudedByDefaultAndTrueExtrudesAny) {
  auto pts = flatRoom(0.3);
  pts.insertPoint(0, 0, 0.3 + kFlatMapThickness + 0.01);  // one point above: a 3D cloud
  EXPECT_FALSE(WorldMap::fromPointCloud(pts, "room", kAutoExtrusion).extruded());
  const WorldMap forced =
      WorldMap::fromPointCloud(pts, "room", {MapSourceOptions::Extrude::kAlways, 0, 2.5});
  EXPECT_TRUE(forced.extruded());
  RasterOptions o;
  o.region = RasterOptions::Region::kMap;
  expectExtruded(forced.rasterize(o), pts, 0, 2.5);
  // Within the flat thickness: still a 2D map.
  auto tilted = flatRoom(0.3);
  tilted.insertPoint(0, 0, 0.3 + kFlatMapThickness - 0.01);
  EXPECT_TRUE(WorldMap::fromPointCloud(tilted, "room", kAutoExtrusion).extruded());
  // The library's default keeps the points as they are.
  EXPECT_FALSE(WorldMap::fromPointCloud(flatRoom(0.3)).extruded());
}

TEST(WorldMapPoints2D, XYTextFilesAndScanSimplemapsAreFlatMaps) {
  // "x y" per line: a 2D point map at z = 0.
  const auto room = flatRoom(0.0);
  const std::string xy = (tempDir() / "room_xy.txt").string();
  ASSERT_TRUE(room.save2D_to_text_file(xy));
  const WorldMap from_xy = WorldMap::loadPointCloud(xy, kAutoExtrusion);
  EXPECT_TRUE(from_xy.extruded()) << from_xy.description();
  EXPECT_NE(from_xy.description().find("at z = 0.00"), std::string::npos);
  RasterOptions o;
  o.region = RasterOptions::Region::kMap;
  expectExtruded(from_xy.rasterize(o), room, 0, 2.5);
  // A simplemap of 2D laser scans (the room, scanned from its middle at 0.3 m).
  mrpt::maps::COccupancyGridMap2D grid(-3, 3, -3, 3, 0.05f);
  for (unsigned j = 0; j < grid.getSizeY(); ++j)
    for (unsigned i = 0; i < grid.getSizeX(); ++i) {
      const double x = grid.idx2x(i), y = grid.idx2y(j);
      grid.setCell(i, j, std::fabs(x) > 2 || std::fabs(y) > 1.5 ? 0.0f : 1.0f);
    }
  mrpt::maps::CSimpleMap sm;
  for (const double x : {-1.0, 1.0}) {
    auto scan = mrpt::obs::CObservation2DRangeScan::Create();
    scan->aperture = static_cast<float>(2 * M_PI);
    scan->maxRange = 10;
    scan->sensorPose = mrpt::poses::CPose3D(0, 0, 0.3, 0, 0, 0);
    grid.laserScanSimulator(*scan, mrpt::poses::CPose2D(x, 0, 0), 0.5f, 720);
    auto sf = mrpt::obs::CSensoryFrame::Create();
    sf->insert(scan);
    sm.insert(mrpt::poses::CPose3DPDFGaussian::Create(mrpt::poses::CPose3D(x, 0, 0, 0, 0, 0)), sf);
  }
  const std::string path = (tempDir() / "scans.simplemap.gz").string();
  {
    mrpt::io::CFileGZOutputStream f(path);
    auto ar = mrpt::serialization::archiveFrom(f);
    ar << sm;
  }
  const WorldMap map = WorldMap::loadSimpleMap(path, kAutoExtrusion);
  EXPECT_TRUE(map.extruded()) << map.description();
  EXPECT_NE(map.description().find("at z = 0.30"), std::string::npos) << map.description();
  mrpt::maps::CSimplePointsMap scanned;
  scanned.loadFromSimpleMap(sm);
  expectExtruded(map.rasterize(o), scanned, 0, 2.5);
  // The walls stand where the room's are (x = 2, within a voxel), the room is free.
  const auto g3 = map.rasterize(o);
  EXPECT_TRUE(g3.cellAt({1.95, 0.0, 2.0}) == OccupancyGrid::kOccupied ||
              g3.cellAt({2.05, 0.0, 2.0}) == OccupancyGrid::kOccupied);
  EXPECT_EQ(g3.cellAt({0.0, 0.0, 2.0}), OccupancyGrid::kFree);
}

TEST(WorldMapPoints2D, MrptSimplemapsAreExtruded) {
  const std::string share = "/usr/share/mrpt/datasets/";
  for (const std::string name :
       {"malaga-cs-fac-building.simplemap.gz", "localization_demo.simplemap.gz"}) {
    if (!fs::exists(share + name)) GTEST_SKIP() << "mrpt-common datasets not installed: " << name;
    const WorldMap map = WorldMap::loadSimpleMap(share + name, kAutoExtrusion);
    EXPECT_TRUE(map.extruded()) << map.description();
    EXPECT_NE(map.description().find("note: a 2D map"), std::string::npos) << map.description();
    RasterOptions o;
    o.resolution = 0.2;
    const auto grid = map.rasterize(o);
    EXPECT_GT(grid.countOccupied(), 1000u) << map.description();
    EXPECT_NEAR(grid.geometry().min.z, 0, 0.2 + kTol);
    EXPECT_NEAR(grid.geometry().max().z, 2.5, 0.2 + kTol);
  }
}

TEST(WorldMapPoints2D, ExtrudeKeyIsReadAndCheckedPerSource) {
  const auto load = [](const std::string& text) {
    mrpt::config::CConfigFileMemory cfg(text);
    MapSourceOptions o;
    loadOptionsStrict(o, cfg, "world");
    return o;
  };
  EXPECT_EQ(load("[world]\nsource = points\npath = a.xyz\n").extrude,
            MapSourceOptions::Extrude::kAuto);
  EXPECT_EQ(load("[world]\nsource = simplemap\npath = a\nextrude = true\n").extrude,
            MapSourceOptions::Extrude::kAlways);
  EXPECT_EQ(load("[world]\nsource = points\npath = a\nextrude = false\n").extrude,
            MapSourceOptions::Extrude::kNever);
  expectThrowsWith([&] { load("[world]\nsource = points\npath = a\nextrude = maybe\n"); },
                   {"[world]", "extrude = maybe", "auto | true | false"});
  expectThrowsWith([&] { load("[world]\nsource = octomap\npath = a.bt\nextrude = true\n"); },
                   {"[world]", "extrude", "points or simplemap only", "octomap"});
}

TEST(WorldMapPoints, NonFinitePointsAreSkippedAndCounted) {
  mrpt::maps::CSimplePointsMap pts;
  pts.insertPoint(0, 0, 0);
  pts.insertPoint(1, 1, 1);
  pts.insertPoint(std::nanf(""), 0, 0);
  const WorldMap map = WorldMap::fromPointCloud(pts, "cloud");
  EXPECT_NE(map.description().find("1 non-finite points skipped"), std::string::npos)
      << map.description();
  EXPECT_DOUBLE_EQ(map.bounds().max.x, 1.0);
}

TEST(WorldMapSimpleMap, LaserScanPointsAreInsertedAtThePose) {
  // One frame: a 3-ray planar scan from a robot at (1, 2) facing +y.
  auto scan = mrpt::obs::CObservation2DRangeScan::Create();
  scan->aperture = static_cast<float>(M_PI / 2);
  scan->rightToLeft = true;
  scan->resizeScanAndAssign(3, 0.0f, false);
  const float ranges[3] = {2.0f, 3.0f, 4.0f};
  for (int n = 0; n < 3; ++n) {
    scan->setScanRange(n, ranges[n]);
    scan->setScanRangeValidity(n, true);
  }
  scan->maxRange = 10.0f;
  auto sf = mrpt::obs::CSensoryFrame::Create();
  sf->insert(scan);
  mrpt::maps::CSimpleMap sm;
  const mrpt::poses::CPose3D robot(1.0, 2.0, 0.0, M_PI / 2, 0, 0);
  sm.insert(mrpt::poses::CPose3DPDFGaussian::Create(robot), sf);
  const WorldMap map = WorldMap::fromSimpleMap(sm);

  // Independent reference: ray n at bearing -45, 0, +45 deg from the robot's heading.
  mrpt::maps::CSimplePointsMap expected;
  for (int n = 0; n < 3; ++n) {
    const double a = M_PI / 2 + (n - 1) * M_PI / 4;
    expected.insertPoint(1.0 + ranges[n] * std::cos(a), 2.0 + ranges[n] * std::sin(a), 0.0);
  }
  constexpr double kPointTol = 1e-5;
  EXPECT_NEAR(map.bounds().min.x, 1.0 - 4.0 * std::sqrt(0.5), kPointTol);
  EXPECT_NEAR(map.bounds().max.x, 1.0 + 2.0 * std::sqrt(0.5), kPointTol);
  EXPECT_NEAR(map.bounds().max.y, 5.0, kPointTol);
  RasterOptions o;
  o.resolution = 0.25;
  expectOccupiedExactlyAtPoints(map.rasterize(o), expected);
}

TEST(WorldMapSimpleMap, RealDatasetLoads) {
  const std::string p = "/usr/share/mrpt/datasets/malaga-cs-fac-building.simplemap.gz";
  if (!fs::exists(p)) GTEST_SKIP() << "mrpt-common datasets not installed: " << p;
  const WorldMap map = WorldMap::loadSimpleMap(p);
  RasterOptions o;
  o.resolution = 0.2;
  const auto grid = map.rasterize(o);
  EXPECT_GT(grid.countOccupied(), 1000u) << map.description();
  EXPECT_GT(map.bounds().max.x - map.bounds().min.x, 10.0) << map.description();
}

TEST(WorldMapSimpleMap, CorruptFileNamesIt) {
  const std::string p = writeFile("junk.simplemap", std::string(200, '\x07'));
  expectThrowsWith([&] { WorldMap::loadSimpleMap(p); }, {p, "simplemap"});
  const std::string missing = (tempDir() / "none.simplemap").string();
  expectThrowsWith([&] { WorldMap::loadSimpleMap(missing); }, {missing, "does not exist"});
}

// ------------------------------------------------------------------ options and config files

TEST(WorldMapOptions, RasterOptionsRoundTripThroughIni) {
  RasterOptions o;
  o.resolution = 0.25;
  o.region = RasterOptions::Region::kBox;
  o.region_min = {-1.5, 2, 0};
  o.region_max = {3, 4.5, 2.75};
  o.unknown_is_occupied = true;
  mrpt::config::CConfigFileMemory cfg;
  o.saveToConfigFile(cfg, "r");
  const mrpt::config::CConfigFileMemory text(cfg.getContent());  // as if read from a file
  RasterOptions back;
  loadOptionsStrict(back, text, "r");
  EXPECT_EQ(back.region, RasterOptions::Region::kBox);
  EXPECT_DOUBLE_EQ(back.resolution, 0.25);
  EXPECT_DOUBLE_EQ(back.region_min.x, -1.5);
  EXPECT_DOUBLE_EQ(back.region_max.z, 2.75);
  EXPECT_TRUE(back.unknown_is_occupied);
  EXPECT_TRUE(std::isinf(back.ignore_below_z) && back.ignore_below_z < 0);  // "-inf" survives
}

TEST(WorldMapOptions, BadValuesNameSectionKeyAndValue) {
  auto load = [](const std::string& text) {
    mrpt::config::CConfigFileMemory cfg(text);
    RasterOptions o;
    loadOptionsStrict(o, cfg, "world.collision");
  };
  expectThrowsWith([&] { load("[world.collision]\nresolutoin = 0.1\n"); },
                   {"[world.collision]", "unknown key 'resolutoin'"});
  expectThrowsWith([&] { load("[world.collision]\nresolution = 0\n"); },
                   {"[world.collision] resolution = 0", "(0, 10]"});
  expectThrowsWith([&] { load("[world.collision]\nresolution = -0.1\n"); }, {"resolution = -0.1"});
  expectThrowsWith([&] { load("[world.collision]\nregion = sphere\n"); }, {"region = sphere"});
  expectThrowsWith([&] { load("[world.collision]\nregion = box\nregion_min = 0 0\n"); },
                   {"region_min = 0 0", "three numbers"});
  expectThrowsWith(
      [&] { load("[world.collision]\nregion = box\nregion_min = 0 0 0\nregion_max = 1 -1 1\n"); },
      {"region_max = 1 -1 1", "must exceed"});
  expectThrowsWith([&] { load("[world.collision]\nignore_below_z = floor\n"); },
                   {"ignore_below_z = floor", "number"});
  expectThrowsWith([&] { load("[world.collision]\nunknown_is_occupied = maybe\n"); },
                   {"unknown_is_occupied = maybe"});
  mrpt::config::CConfigFileMemory cfg("[world]\nsource = lidar\npath = x\n");
  expectThrowsWith([&] { WorldMap::fromConfig(cfg, "world", "."); }, {"[world] source = lidar"});
  mrpt::config::CConfigFileMemory no_path("[world]\nsource = octomap\n");
  expectThrowsWith([&] { WorldMap::fromConfig(no_path, "world", "."); }, {"[world] path"});
}

TEST(WorldMapOptions, RelativePathsAreTakenFromTheIniFolder) {
  const fs::path dir = tempDir() / "cfg";
  fs::create_directories(dir / "maps");
  std::ofstream(dir / "maps" / "w.ini")
      << "[b]\ntype = box\ncenter = 0 0\nsize = 1 1\nheight = 2\n";
  std::ofstream(dir / "scene.ini") << "[world]\nsource = primitives\npath = maps/w.ini\n";
  const WorldMap map = WorldMap::loadFromConfigFile((dir / "scene.ini").string());
  EXPECT_EQ(map.source(), WorldMap::Source::kPrimitives);
  EXPECT_DOUBLE_EQ(map.bounds().max.z, 2.0);
  std::ofstream(dir / "bad.ini") << "[world]\nsource = primitives\npath = maps/none.ini\n";
  expectThrowsWith([&] { WorldMap::loadFromConfigFile((dir / "bad.ini").string()); },
                   {"bad.ini", "none.ini"});
}

TEST(WorldMapOptions, ShippedConfigsLoad) {
  const std::string root = std::string(CINECHASER_SHARE_DIR) + "/..";
  const WorldMap city = WorldMap::loadFromConfigFile(root + "/config/default.ini");
  EXPECT_EQ(city.source(), WorldMap::Source::kPrimitives);
  const RasterOptions vis = loadRasterOptions(root + "/config/default.ini", "world.visibility");
  EXPECT_TRUE(vis.floor_auto);  // the default of a visibility section: the floor is removed
  if (!fs::exists(kGeb079)) GTEST_SKIP() << "missing " << kGeb079;
  const WorldMap geb = WorldMap::loadFromConfigFile(root + "/config/geb079.ini");
  EXPECT_EQ(geb.source(), WorldMap::Source::kOctoMap);
  const RasterOptions col = loadRasterOptions(root + "/config/geb079.ini", "world.collision");
  EXPECT_TRUE(col.unknown_is_occupied);
}

// ------------------------------------------------------------------ queries outside the grid

TEST(WorldMapQueries, OutsideTheGridHasDocumentedValues) {
  const WorldMap map = WorldMap::fromPrimitives([] {
    PrimitiveWorld w;
    w.add(PrimitiveWorld::box("b", 0, 0, 1, 1, 1));
    w.setBounds({{-2, -2, 0}, {2, 2, 2}});
    return w;
  }());
  RasterOptions o;
  o.resolution = 0.1;
  o.region = RasterOptions::Region::kMap;  // the grid ends at the bounds, 1.5 m from the box
  const auto grid = map.rasterize(o);
  EXPECT_EQ(grid.cellAt({5, 0, 0.5}), OccupancyGrid::kUnknown);  // default
  EXPECT_EQ(grid.cellAt({5, 0, 0.5}, OccupancyGrid::kOccupied),
            OccupancyGrid::kOccupied);  // caller's
  EXPECT_EQ(grid.cellAt({0, 0, 0.5}), OccupancyGrid::kOccupied);
  // The ESDF clamps outside points to the grid box: phi there is the face value.
  const Esdf esdf = Esdf::compute(grid);
  EXPECT_FALSE(esdf.contains({5, 0, 0.45}));
  EXPECT_DOUBLE_EQ(esdf.distance({5, 0.05, 0.45}), esdf.distance({2, 0.05, 0.45}));
  EXPECT_GT(esdf.distance({5, 0.05, 0.45}), 1.0);
}

// Grid sizes are computed in floating point and checked against the memory budget before
// anything is allocated or converted to int.
TEST(GridGeometry, HugeOrNonFiniteBoundsAreRefusedNamingSizeAndBytes) {
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& hi : {mrpt::math::TPoint3D{1e9, 1, 1}, mrpt::math::TPoint3D{1e12, 1e12, 1e12},
                         mrpt::math::TPoint3D{100, 100, 100}}) {
    try {
      GridGeometry::covering({0, 0, 0}, hi, 0.1, 4e9);
      ADD_FAILURE() << "accepted " << hi.asString();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("cells"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("GB"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(GridGeometry::covering({0, 0, 0}, {inf, 1, 1}, 0.1), std::invalid_argument);
  EXPECT_THROW(GridGeometry::covering({-inf, 0, 0}, {1, 1, 1}, 0.1), std::invalid_argument);
  const GridGeometry g = GridGeometry::covering({0, 0, 0}, {10, 10, 4}, 0.1, 4e9);
  EXPECT_EQ(g.nx, 100);
  EXPECT_EQ(g.nz, 40);
  for (const auto& p : {mrpt::math::TPoint3D{1e200, 0, 0}, mrpt::math::TPoint3D{-1e200, 0, 0},
                        mrpt::math::TPoint3D{std::nan(""), 0, 0}}) {
    const auto c = g.cellOf(p);
    EXPECT_FALSE(g.validCell(c[0], c[1], c[2])) << p.asString();
  }
}

TEST(WorldMap, PointCloudOutlierDoesNotCollapseTheGrid) {
  mrpt::maps::CSimplePointsMap pts;
  pts.insertPoint(0, 0, 0);
  pts.insertPoint(1, 1, 1);
  pts.insertPoint(1e9, 0, 0);
  try {
    const OccupancyGrid grid = WorldMap::fromPointCloud(pts).rasterize(RasterOptions{});
    ADD_FAILURE() << "rasterised into " << grid.geometry().nx << " x " << grid.geometry().ny
                  << " x " << grid.geometry().nz << " cells";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("GB"), std::string::npos) << e.what();
  }
}

TEST(WorldMap, OctoMapWithFarApartVoxelsIsRefusedBeforeAllocating) {
  octomap::OcTree tree(kLeaf);
  tree.updateNode(octomap::point3d(0.05f, 0.05f, 0.05f), true);
  tree.updateNode(octomap::point3d(150.05f, 150.05f, 150.05f), true);
  const WorldMap map = WorldMap::loadOctoMap(writeTree(tree, "far_apart.bt"));
  RasterOptions o;
  try {
    map.rasterize(o);
    ADD_FAILURE() << "rasterised";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("far_apart.bt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("memory budget of 4 GB"), std::string::npos) << e.what();
  }
  o.region = RasterOptions::Region::kBox;
  o.region_min = {-1, -1, -1};
  o.region_max = {1, 1, 1};
  EXPECT_EQ(map.rasterize(o).geometry().nx, 20);
}

// ------------------------------------------------------------------ region = content

/// 20 m x 20 m of ground with a 5 m block on it, inside bounds 10 times larger on every axis.
PrimitiveWorld tenfoldBoundsWorld() {
  PrimitiveWorld w;
  w.add(PrimitiveWorld::ground("ground", -10, -10, 10, 10, 0, 0.2));
  w.add(PrimitiveWorld::box("block", 2, 2, 2, 2, 5));
  w.setBounds({{-100, -100, -0.2}, {100, 100, 50}});
  return w;
}

FlightEnvelope envelopeOf(const mrpt::math::TPoint3D& lo, const mrpt::math::TPoint3D& hi) {
  FlightEnvelope e;
  e.box = {lo, hi};
  return e;
}

TEST(WorldMapContent, FieldCoversTheContentNotTheTenfoldBounds) {
  const WorldMap map = WorldMap::fromPrimitives(tenfoldBoundsWorld());
  RasterOptions content;
  RasterOptions whole = content;
  whole.region = RasterOptions::Region::kMap;
  whole.max_memory_gb = 1e6;  // only the geometry is computed
  const auto env = envelopeOf({-5, -5, 0.3}, {5, 5, 4.3});
  const GridGeometry c = map.gridGeometry(content, &env), m = map.gridGeometry(whole);
  // Content: x, y -10..10, z -0.2..5 (the block's top lies within the band 0.3 - 2 .. 4.3 + 2).
  EXPECT_EQ(c.nx, 200);
  EXPECT_EQ(c.ny, 200);
  EXPECT_EQ(c.nz, 52);
  EXPECT_NEAR(c.min.x, -10, 1e-9);
  EXPECT_NEAR(c.min.z, -0.2, 1e-9);
  EXPECT_EQ(m.nx, 2000);
  EXPECT_EQ(m.nz, 502);
  EXPECT_GE(static_cast<double>(m.size()), 900.0 * c.size());
  // 2.08 M cells: 27 MB at the peak of the distance field, against 26 GB for the bounds.
  EXPECT_LT(c.size() * GridGeometry::kPeakBytesPerCell, 30e6);
  // The grid holds the same cells as a grid over the bounds would.
  const OccupancyGrid grid = map.rasterize(content, nullptr, &env);
  for (const mrpt::math::TPoint3D p : {mrpt::math::TPoint3D{2, 2, 2.55}, {0, 0, -0.05}})
    EXPECT_EQ(grid.cellAt(p), OccupancyGrid::kOccupied) << p.asString();
  EXPECT_EQ(grid.cellAt({-5, -5, 2}), OccupancyGrid::kFree);
}

TEST(WorldMapContent, ContentAboveTheFlightBandIsCutWithItsMargin) {
  PrimitiveWorld w = tenfoldBoundsWorld();
  w.add(PrimitiveWorld::box("tower", -6, -6, 2, 2, 40));
  const WorldMap map = WorldMap::fromPrimitives(w);
  RasterOptions o;
  const auto env = envelopeOf({-5, -5, 0.3}, {5, 5, 4.3});
  const GridGeometry g = map.gridGeometry(o, &env);
  EXPECT_NEAR(g.min.z, -0.2, 1e-9);
  EXPECT_NEAR(g.max().z, 4.3 + o.content_margin, 0.05 + 1e-9);  // snapped up to 6.3
  EXPECT_EQ(g.nz, 65);
  o.content_margin = 0.5;
  EXPECT_NEAR(map.gridGeometry(o, &env).max().z, 4.8, 0.1 + 1e-9);
  // Without an envelope the whole content counts.
  EXPECT_NEAR(map.gridGeometry(RasterOptions{}).max().z, 40, 1e-9);
}

TEST(WorldMapContent, EnvelopeBeyondTheContentIsCovered) {
  const WorldMap map = WorldMap::fromPrimitives(tenfoldBoundsWorld());
  const auto env = envelopeOf({5, -3, 0.3}, {25, 3, 4.3});  // a path leaving the content
  const GridGeometry g = map.gridGeometry(RasterOptions{}, &env);
  EXPECT_NEAR(g.min.x, -10, 1e-9);
  EXPECT_NEAR(g.max().x, 25, 1e-9);
  // ... but not the map's bounds (-100 .. 100).
  const auto far = envelopeOf({5, -3, 0.3}, {250, 3, 4.3});
  EXPECT_NEAR(map.gridGeometry(RasterOptions{}, &far).max().x, 100, 1e-9);
  EXPECT_NEAR(g.min.y, -10, 1e-9);
  EXPECT_NEAR(g.max().z, 5, 1e-9);
  // A map with no content inside the band: the envelope alone (within the map's x, y).
  PrimitiveWorld high;
  high.add(PrimitiveWorld::box("roof", 0, 0, 4, 4, 1, 0, 30));
  high.setBounds({{-50, -50, 0}, {50, 50, 31}});
  const GridGeometry h = WorldMap::fromPrimitives(high).gridGeometry(RasterOptions{}, &env);
  EXPECT_NEAR(h.min.x, 5, 1e-9);
  EXPECT_NEAR(h.min.z, 0.3, 0.1);
  EXPECT_NEAR(h.max().z, 4.3, 0.1);
}

TEST(WorldMapContent, OctoMapContentIsItsOccupiedLeaves) {
  // Occupied voxels in 10 x 10 x 3 m; free voxels stretch the bounds to 100 x 100 x 30 m.
  octomap::OcTree tree(kLeaf);
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j)
      tree.updateNode(octomap::point3d(i * 0.1f + 0.05f, j * 0.1f + 0.05f, 0.05f), true);
  for (int k = 0; k < 30; ++k)
    tree.updateNode(octomap::point3d(5.05f, 5.05f, k * 0.1f + 0.05f), true);
  tree.updateNode(octomap::point3d(-44.95f, -44.95f, -13.95f), false);
  tree.updateNode(octomap::point3d(55.05f, 55.05f, 16.05f), false);
  tree.updateInnerOccupancy();
  const WorldMap map = WorldMap::loadOctoMap(writeTree(tree, "tenfold.bt"));
  mrpt::math::TBoundingBox content;
  ASSERT_TRUE(map.contentBounds(content));
  EXPECT_NEAR(content.min.x, 0, 1e-6);
  EXPECT_NEAR(content.max.x, 10, 1e-6);
  EXPECT_NEAR(content.max.z, 3, 1e-6);
  EXPECT_GE(map.bounds().max.x - map.bounds().min.x, 99.0);
  RasterOptions o;
  o.resolution = kLeaf;
  const GridGeometry g = map.gridGeometry(o);
  EXPECT_EQ(g.nx, 100);
  EXPECT_EQ(g.ny, 100);
  EXPECT_EQ(g.nz, 30);
  // Cut to a band: only the layers within 0..1 m + the margin.
  ASSERT_TRUE(map.contentBounds(content, 0.5, 1.0));
  EXPECT_NEAR(content.min.z, 0.5, 1e-9);
  EXPECT_NEAR(content.max.z, 1.0, 1e-9);
  EXPECT_NEAR(content.max.x - content.min.x, 0.1, 1e-6);  // the column only
}

TEST(WorldMapContent, ContentMarginIsValidated) {
  RasterOptions o;
  o.content_margin = -1;
  EXPECT_THROW(o.validate("world.collision"), ConfigError);
  o.content_margin = std::numeric_limits<double>::infinity();
  EXPECT_THROW(o.validate("world.collision"), ConfigError);
}

TEST(WorldMapContent, CollisionDefaultsTurnUnknownInsideTheContentIntoObstacles) {
  const auto tree = makeTree();  // scattered free and occupied voxels: unknown ones between
  const WorldMap map = WorldMap::loadOctoMap(writeTree(tree, "unknown_auto.bt"));
  mrpt::math::TBoundingBox content;
  ASSERT_TRUE(map.contentBounds(content));
  // A grid reaching 1 m beyond the content on every side, as an envelope would make it.
  RasterOptions plain;
  plain.resolution = kLeaf;
  plain.region = RasterOptions::Region::kBox;
  plain.region_min = content.min - mrpt::math::TPoint3D(1, 1, 1);
  plain.region_max = content.max + mrpt::math::TPoint3D(1, 1, 1);
  RasterOptions collision = RasterOptions::collisionDefaults();
  collision.resolution = kLeaf;
  collision.region = plain.region;
  collision.region_min = plain.region_min;
  collision.region_max = plain.region_max;
  EXPECT_TRUE(RasterOptions::defaultsFor("world.collision").unknown_auto);
  EXPECT_FALSE(RasterOptions::defaultsFor("world.visibility").unknown_auto);
  const auto a = map.rasterize(plain), b = map.rasterize(collision);
  const auto& g = a.geometry();
  ASSERT_EQ(g.size(), b.geometry().size());
  std::size_t turned = 0, kept_unknown = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        const bool in_content = c.x >= content.min.x && c.x <= content.max.x &&
                                c.y >= content.min.y && c.y <= content.max.y &&
                                c.z >= content.min.z && c.z <= content.max.z;
        const Cell expected = a.cell(i, j, k) == OccupancyGrid::kUnknown && in_content
                                  ? OccupancyGrid::kOccupied
                                  : a.cell(i, j, k);
        ASSERT_EQ(b.cell(i, j, k), expected) << i << " " << j << " " << k;
        turned += expected != a.cell(i, j, k);
        kept_unknown += b.cell(i, j, k) == OccupancyGrid::kUnknown;
      }
  EXPECT_GT(turned, 100u);
  EXPECT_GT(kept_unknown, 100u);  // outside the content
  // The key reads and writes "auto".
  mrpt::config::CConfigFileMemory cfg;
  collision.saveToConfigFile(cfg, "world.collision");
  EXPECT_NE(cfg.getContent().find("unknown_is_occupied"), std::string::npos);
  const mrpt::config::CConfigFileMemory text(cfg.getContent());  // as if read from a file
  RasterOptions back;
  back.loadFromConfigFile(text, "world.collision");
  EXPECT_TRUE(back.unknown_auto);
  EXPECT_FALSE(back.unknown_is_occupied);
}

// ------------------------------------------------------------------ 2D gridmaps

/// A 4 m x 4 m grid at 0.1 m: a wall along x in [1, 1.1), free cells for y < 0, the rest unknown.
mrpt::maps::COccupancyGridMap2D makeGridMap() {
  mrpt::maps::COccupancyGridMap2D grid(-2, 2, -2, 2, 0.1f);
  for (unsigned j = 0; j < grid.getSizeY(); ++j)
    for (unsigned i = 0; i < grid.getSizeX(); ++i) {
      const double x = grid.idx2x(i), y = grid.idx2y(j);
      grid.setCell(i, j, x > 1 && x < 1.1 ? 0.0f : y < 0 ? 1.0f : 0.5f);
    }
  return grid;
}

Cell gridMapState(const mrpt::maps::COccupancyGridMap2D& grid, double x, double y) {
  const float p = grid.getPos(static_cast<float>(x), static_cast<float>(y));
  return p < 0.45f   ? OccupancyGrid::kOccupied
         : p > 0.55f ? OccupancyGrid::kFree
                     : OccupancyGrid::kUnknown;
}

TEST(WorldMapGridMap, CellsAreExtrudedToTheWallHeightWithANote) {
  const auto grid2d = makeGridMap();
  const WorldMap map = WorldMap::fromGridMap(grid2d, 0.0, 2.5);
  EXPECT_EQ(map.source(), WorldMap::Source::kGridMap2D);
  EXPECT_NE(map.description().find("a 2D map, extruded to walls from z = 0 to 2.5 m"),
            std::string::npos)
      << map.description();
  EXPECT_NEAR(map.bounds().max.z, 2.5, 1e-9);
  RasterOptions o;
  o.region = RasterOptions::Region::kMap;
  const OccupancyGrid g3 = map.rasterize(o);
  const auto& g = g3.geometry();
  EXPECT_EQ(g.nz, 25);
  std::size_t walls = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        ASSERT_EQ(g3.cell(i, j, k), gridMapState(grid2d, c.x, c.y)) << c.asString();
        walls += g3.occupied(i, j, k);
      }
  EXPECT_EQ(walls, 40u * 25u);  // one column of 40 cells, 25 layers
  mrpt::math::TBoundingBox content;
  ASSERT_TRUE(map.contentBounds(content));
  EXPECT_NEAR(content.min.x, 1.0, 1e-5);
  EXPECT_NEAR(content.max.x, 1.1, 1e-5);
  EXPECT_NEAR(content.max.z, 2.5, 1e-9);
}

TEST(WorldMapGridMap, GridmapFilesRoundTripAndImagesNeedTheirResolution) {
  const auto grid2d = makeGridMap();
  const std::string path = (tempDir() / "room.gridmap.gz").string();
  {
    mrpt::io::CFileGZOutputStream f(path);
    auto ar = mrpt::serialization::archiveFrom(f);
    ar << grid2d;
  }
  const WorldMap map = WorldMap::loadGridMap(path, 0.2, 3.0);
  RasterOptions o;
  o.region = RasterOptions::Region::kMap;
  const auto a = map.rasterize(o), b = WorldMap::fromGridMap(grid2d, 0.2, 3.0).rasterize(o);
  ASSERT_EQ(a.geometry().size(), b.geometry().size());
  for (std::size_t idx = 0; idx < a.geometry().size(); ++idx)
    ASSERT_EQ(a.cellAtIndex(idx), b.cellAtIndex(idx)) << idx;
  expectThrowsWith([&] { WorldMap::loadGridMap(writeFile("map.png", "not an image"), 0, 2.5); },
                   {"map.png", "image_resolution"});
  expectThrowsWith(
      [&] { WorldMap::loadGridMap(writeFile("bad.gridmap", "garbage bytes"), 0, 2.5); },
      {"bad.gridmap", "not a readable COccupancyGridMap2D"});
  MapSourceOptions opts;
  opts.source = MapSourceOptions::Source::kGridMap;
  opts.path = path;
  opts.wall_height = 0;
  EXPECT_THROW(opts.validate("world"), ConfigError);
}

TEST(WorldMapGridMap, MrptDatasetsLoad) {
  const std::string share = "/usr/share/mrpt/datasets/";
  for (const std::string name :
       {"2006-MalagaCampus.gridmap.gz", "uwb_ro-localization_demo_map.gridmap.gz"}) {
    if (!fs::exists(share + name)) GTEST_SKIP() << "mrpt-common datasets not installed: " << name;
    const WorldMap map = WorldMap::loadGridMap(share + name, 0, 2.5);
    RasterOptions o;
    o.resolution = 0.5;
    const auto grid = map.rasterize(o);
    EXPECT_GT(grid.countOccupied(), 100u) << map.description();
    EXPECT_NE(map.description().find("extruded to walls"), std::string::npos);
    EXPECT_NEAR(grid.geometry().max().z, 2.5, 0.5);
  }
  const std::string image = share + "graphslam-engine-demos/basic_map.png";
  if (!fs::exists(image)) GTEST_SKIP() << "mrpt-common datasets not installed: " << image;
  const WorldMap map = WorldMap::loadGridMap(image, 0, 2.0, 0.05);
  RasterOptions o;
  o.resolution = 0.2;
  EXPECT_GT(map.rasterize(o).countOccupied(), 100u) << map.description();
}

}  // namespace
}  // namespace cinechaser
