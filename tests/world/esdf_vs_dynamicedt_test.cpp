// Our exact ESDF against OctoMap's DynamicEDT3D / DynamicEDTOctomap on the same cells:
// equal on free cells below DynamicEDT3D's cap, capped above it, 0 (ours < 0) inside obstacles.
#include <DynamicEdtReference.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/WorldMap.h>
#include <dynamicEDT3D/dynamicEDTOctomap.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <filesystem>
#include <limits>

namespace cinechaser {
namespace {

constexpr double kDistTol = 1e-4;  // [m] float storage in both fields

const std::string kGeb079 = std::string(CINECHASER_SHARED_DATA_DIR) + "/geb079.bt";

/// [m] exact distance from free cell (i,j,k) to the nearest occupied cell centre, by search.
double bruteForce(const OccupancyGrid& grid, int i, int j, int k, double radius) {
  const auto& g = grid.geometry();
  const int r = static_cast<int>(std::ceil(radius / g.resolution)) + 1;
  double best = std::numeric_limits<double>::infinity();
  for (int c = std::max(0, k - r); c <= std::min(g.nz - 1, k + r); ++c)
    for (int b = std::max(0, j - r); b <= std::min(g.ny - 1, j + r); ++b)
      for (int a = std::max(0, i - r); a <= std::min(g.nx - 1, i + r); ++a)
        if (grid.occupied(a, b, c))
          best = std::min(
              best, std::sqrt(double((a - i) * (a - i) + (b - j) * (b - j) + (c - k) * (c - k))));
  return best * g.resolution;
}

/// Compares cell by cell; `theirs` is unsigned and capped at `cap` [m] (up to one voxel more).
/// DynamicEDT3D propagates obstacles between neighbours and is not always exact: where it
/// reports more than we do, a brute-force search must confirm our value, and such cells
/// must be rare.
void expectEqualUpToCap(const Esdf& ours, const std::vector<float>& theirs,
                        const OccupancyGrid& grid, double cap) {
  constexpr double kMaxInexactFraction = 1e-3;
  const auto& g = grid.geometry();
  std::size_t compared = 0, capped = 0, inexact = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t idx = g.index(i, j, k);
        const double mine = ours.cellDistanceAtIndex(idx), ref = theirs[idx];
        if (grid.cellAtIndex(idx) == OccupancyGrid::kOccupied) {
          ASSERT_LT(mine, 0.0) << idx;
          ASSERT_EQ(ref, 0.0f) << idx;
        } else if (mine < cap) {
          ++compared;
          if (std::abs(mine - ref) <= kDistTol) continue;
          ASSERT_GT(ref, mine) << i << " " << j << " " << k;
          ASSERT_NEAR(mine, bruteForce(grid, i, j, k, mine), kDistTol) << i << " " << j << " " << k;
          ++inexact;
        } else {
          ASSERT_GE(ref, cap - kDistTol) << idx;
          ASSERT_LE(ref, cap + g.resolution + kDistTol) << idx;
          ++capped;
        }
      }
  EXPECT_GT(compared, g.size() / 4);
  EXPECT_LE(inexact, kMaxInexactFraction * compared);
  std::printf(
      "%zu free cells below the %.2f m cap (%zu where DynamicEDT3D overestimates), %zu beyond\n",
      compared, cap, inexact, capped);
}

class EsdfVsDynamicEdtCity : public ::testing::TestWithParam<double> {};

TEST_P(EsdfVsDynamicEdtCity, EqualOnTheDefaultWorld) {
  const double cap = GetParam();
  const WorldMap map =
      WorldMap::loadPrimitives(std::string(CINECHASER_SHARE_DIR) + "/worlds/city.ini");
  RasterOptions o;
  o.resolution = 0.2;
  const OccupancyGrid grid = map.rasterize(o);
  const Esdf esdf = Esdf::compute(grid);
  expectEqualUpToCap(esdf, dynamicEdtDistances(grid, cap), grid, cap);
}

// The authors' 2 m cap, and a cap beyond the grid diagonal (no capping at all).
INSTANTIATE_TEST_SUITE_P(Caps, EsdfVsDynamicEdtCity, ::testing::Values(2.0, 50.0));

/// On the real map: our octree rasterisation + ESDF against DynamicEDTOctomap reading the
/// octree itself, over the same box of cells, with unknown space free and occupied.
TEST(EsdfVsDynamicEdtOctomap, EqualOnGeb079) {
  if (!std::filesystem::exists(kGeb079)) GTEST_SKIP() << "missing " << kGeb079;
  const WorldMap map = WorldMap::loadOctoMap(kGeb079);
  octomap::OcTree tree(0.08);
  ASSERT_TRUE(tree.readBinary(kGeb079));
  constexpr double kCap = 1.5;
  for (bool unknown_occupied : {false, true}) {
    RasterOptions o;
    o.resolution = 0.08;
    o.region = RasterOptions::Region::kBox;
    o.region_min = {-4, -4, -0.4};
    o.region_max = {6, 4, 2.9};
    o.unknown_is_occupied = unknown_occupied;
    const OccupancyGrid grid = map.rasterize(o);
    const auto& g = grid.geometry();
    const Esdf esdf = Esdf::compute(grid);
    const float half = static_cast<float>(0.5 * g.resolution);
    const auto hi = g.max();
    DynamicEDTOctomap ref(static_cast<float>(kCap), &tree,
                          octomap::point3d(g.min.x + half, g.min.y + half, g.min.z + half),
                          octomap::point3d(hi.x - half, hi.y - half, hi.z - half),
                          unknown_occupied);
    ref.update(true);
    std::vector<float> theirs(g.size());
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const auto c = g.cellCenter(i, j, k);
          theirs[g.index(i, j, k)] = ref.getDistance(octomap::point3d(c.x, c.y, c.z));
        }
    SCOPED_TRACE(unknown_occupied ? "unknown occupied" : "unknown free");
    expectEqualUpToCap(esdf, theirs, grid, kCap);
  }
}

}  // namespace
}  // namespace cinechaser
