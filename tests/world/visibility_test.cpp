#include <cinechaser/world/Visibility.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

namespace cinechaser {
namespace {

constexpr double kExact = 0.0;        // psi is a min over stored floats: bit-identical
constexpr double kSampleStep = 1e-4;  // [m] dense sampling step of the reference traversal
constexpr double kBoxTol = 1e-9;      // [m] segment-voxel touching tolerance

OccupancyGrid blockWorld(std::mt19937& rng, int n_blocks, const GridGeometry& g) {
  OccupancyGrid grid(g);
  std::uniform_int_distribution<int> ux(0, g.nx - 1), uy(0, g.ny - 1), uz(0, g.nz - 1), us(1, 4);
  for (int b = 0; b < n_blocks; ++b) {
    const int i0 = ux(rng), j0 = uy(rng), k0 = uz(rng), s = us(rng);
    for (int k = k0; k < std::min(g.nz, k0 + s); ++k)
      for (int j = j0; j < std::min(g.ny, j0 + s); ++j)
        for (int i = i0; i < std::min(g.nx, i0 + s); ++i)
          grid.setCell(i, j, k, OccupancyGrid::kOccupied);
  }
  return grid;
}

GridGeometry geometry(int nx, int ny, int nz, double res) {
  GridGeometry g;
  g.min = {-1.0, -2.0, 0.0};
  g.resolution = res;
  g.nx = nx, g.ny = ny, g.nz = nz;
  return g;
}

// Does segment a-b touch the closed box of voxel (i,j,k)? (slab test)
bool segmentTouchesVoxel(const GridGeometry& g, const mrpt::math::TPoint3D& a,
                         const mrpt::math::TPoint3D& b, int i, int j, int k) {
  const auto c = g.cellCenter(i, j, k);
  const double h = 0.5 * g.resolution + kBoxTol;
  double t0 = 0, t1 = 1;
  for (int ax = 0; ax < 3; ++ax) {
    const double d = b[ax] - a[ax];
    const double lo = c[ax] - h - a[ax], hi = c[ax] + h - a[ax];
    if (std::abs(d) < 1e-15) {
      if (lo > 0 || hi < 0) return false;
      continue;
    }
    double s0 = lo / d, s1 = hi / d;
    if (s0 > s1) std::swap(s0, s1);
    t0 = std::max(t0, s0);
    t1 = std::min(t1, s1);
  }
  return t0 <= t1;
}

TEST(Visibility, TraversalIsExactlyTheVoxelsTheSegmentCrosses) {
  const GridGeometry g = geometry(20, 18, 12, 0.1);
  std::mt19937 rng(21);
  const auto M = g.max();
  std::uniform_real_distribution<double> ux(g.min.x - 0.3, M.x + 0.3), uy(g.min.y - 0.3, M.y + 0.3),
      uz(g.min.z - 0.3, M.z + 0.3);
  for (int n = 0; n < 300; ++n) {
    const mrpt::math::TPoint3D a{ux(rng), uy(rng), uz(rng)}, b{ux(rng), uy(rng), uz(rng)};
    const auto cells = traverseVoxels(g, a, b);
    const std::set<std::size_t> visited(cells.begin(), cells.end());
    ASSERT_EQ(visited.size(), cells.size()) << "a voxel visited twice";
    // Every visited voxel is touched by the segment.
    for (std::size_t idx : cells) {
      const int i = static_cast<int>(idx % g.nx), j = static_cast<int>((idx / g.nx) % g.ny),
                k = static_cast<int>(idx / (static_cast<std::size_t>(g.nx) * g.ny));
      ASSERT_TRUE(segmentTouchesVoxel(g, a, b, i, j, k)) << "spurious voxel";
    }
    // Every voxel that dense samples of the segment fall into is visited.
    const double L = (b - a).norm();
    const int steps = static_cast<int>(L / kSampleStep) + 1;
    for (int s = 0; s <= steps; s += 7) {
      const auto p = a + (b - a) * (double(s) / steps);
      const auto c = g.cellOf(p);
      if (!g.validCell(c[0], c[1], c[2])) continue;
      ASSERT_TRUE(visited.count(g.index(c[0], c[1], c[2]))) << "missed voxel at sample " << s;
    }
  }
}

TEST(Visibility, AcceleratedEqualsPlainTraversal) {
  const GridGeometry g = geometry(40, 36, 16, 0.1);
  std::mt19937 rng(22);
  for (int w = 0; w < 5; ++w) {
    const Esdf esdf = Esdf::compute(blockWorld(rng, 15 + 10 * w, g));
    const auto M = g.max();
    std::uniform_real_distribution<double> ux(g.min.x, M.x), uy(g.min.y, M.y), uz(g.min.z, M.z);
    for (int n = 0; n < 2000; ++n) {
      const mrpt::math::TPoint3D a{ux(rng), uy(rng), uz(rng)}, b{ux(rng), uy(rng), uz(rng)};
      ASSERT_NEAR(visibility(esdf, a, b), visibilityReference(esdf, a, b), kExact)
          << a.asString() << " -> " << b.asString();
    }
    // Degenerate ties: endpoints on voxel corners, faces and centres.
    std::uniform_int_distribution<int> ci(0, g.nx - 1), cj(0, g.ny - 1), ck(0, g.nz - 1),
        half(0, 1);
    for (int n = 0; n < 2000; ++n) {
      auto snap = [&]() {
        const double o = half(rng) ? 0.5 * g.resolution : 0.0;
        return mrpt::math::TPoint3D{g.min.x + ci(rng) * g.resolution + o,
                                    g.min.y + cj(rng) * g.resolution,
                                    g.min.z + ck(rng) * g.resolution + o};
      };
      const auto a = snap(), b = snap();
      ASSERT_NEAR(visibility(esdf, a, b), visibilityReference(esdf, a, b), kExact)
          << a.asString() << " -> " << b.asString();
    }
  }
}

TEST(Visibility, NonPositiveExactlyWhenTheLineOfSightCrossesAnObstacle) {
  const GridGeometry g = geometry(30, 30, 10, 0.1);
  std::mt19937 rng(23);
  const OccupancyGrid grid = blockWorld(rng, 40, g);
  const Esdf esdf = Esdf::compute(grid);
  const auto M = g.max();
  std::uniform_real_distribution<double> ux(g.min.x, M.x), uy(g.min.y, M.y), uz(g.min.z, M.z);
  int blocked = 0, clear = 0;
  for (int n = 0; n < 3000; ++n) {
    const mrpt::math::TPoint3D a{ux(rng), uy(rng), uz(rng)}, b{ux(rng), uy(rng), uz(rng)};
    bool crosses = false;
    for (std::size_t idx : traverseVoxels(g, a, b))
      crosses |= grid.cellAtIndex(idx) == OccupancyGrid::kOccupied;
    const double psi = visibility(esdf, a, b);
    ASSERT_EQ(psi <= 0, crosses);
    (crosses ? blocked : clear)++;
  }
  EXPECT_GT(blocked, 100);
  EXPECT_GT(clear, 100);
}

TEST(Visibility, OpenSpaceIsTheMinimumOverTheSegment) {
  GridGeometry g = geometry(50, 10, 10, 0.1);
  OccupancyGrid grid(g);
  grid.setCell(25, 0, 0, OccupancyGrid::kOccupied);
  const Esdf esdf = Esdf::compute(grid);
  // A segment along x at row j=9, k=9: its closest voxel centre is (25,9,9).
  const auto a = g.cellCenter(2, 9, 9), b = g.cellCenter(47, 9, 9);
  EXPECT_NEAR(visibility(esdf, a, b), std::sqrt(81.0 + 81.0) * 0.1, 1e-6);
  EXPECT_NEAR(visibility(esdf, a, a), esdf.cellDistance(2, 9, 9), 1e-6);
}

TEST(Visibility, SegmentsOutsideTheGrid) {
  GridGeometry g = geometry(10, 10, 10, 0.1);
  OccupancyGrid grid(g);
  grid.setCell(5, 5, 5, OccupancyGrid::kOccupied);
  const Esdf esdf = Esdf::compute(grid);
  // Entirely outside: phi of the voxel nearest to x_c.
  EXPECT_DOUBLE_EQ(visibility(esdf, {-10, -10, -10}, {-9, -9, -10}), esdf.cellDistance(0, 0, 0));
  // Crossing the grid through the obstacle: clipped part is traversed.
  const auto c = g.cellCenter(5, 5, 5);
  EXPECT_LE(visibility(esdf, {c.x - 10, c.y, c.z}, {c.x + 10, c.y, c.z}), 0.0);
}

TEST(Visibility, FieldEqualsPerRayDefinition) {
  const GridGeometry g = geometry(60, 60, 20, 0.1);
  std::mt19937 rng(24);
  const Esdf esdf = Esdf::compute(blockWorld(rng, 60, g));
  GridGeometry local;
  local.min = {-0.8, -1.7, 0.05};
  local.resolution = 0.27;  // deliberately not aligned with the ESDF
  local.nx = 20, local.ny = 20, local.nz = 7;
  const mrpt::math::TPoint3D target{2.0, 1.0, 0.9};
  const double range = 4.0;
  const VisibilityField f = computeVisibilityField(esdf, target, local, range);
  int computed = 0;
  for (int k = 0; k < local.nz; ++k)
    for (int j = 0; j < local.ny; ++j)
      for (int i = 0; i < local.nx; ++i) {
        const auto c = local.cellCenter(i, j, k);
        if ((c - target).norm() > range) {
          ASSERT_TRUE(std::isinf(f.at(i, j, k)) && f.at(i, j, k) < 0);
          continue;
        }
        ++computed;
        ASSERT_EQ(f.at(i, j, k), static_cast<float>(visibilityReference(esdf, c, target)))
            << c.asString();
        ASSERT_NEAR(f.interpolate(c), f.at(i, j, k), 1e-6);
      }
  EXPECT_GT(computed, 500);
}

}  // namespace
}  // namespace cinechaser

namespace cinechaser {
namespace {

// Regression: a ray whose x component is a rounding error (1e-16) once looped forever.
TEST(Visibility, NearlyAxisParallelRaysTerminateAndMatchTheReference) {
  const GridGeometry g = geometry(40, 40, 20, 0.1);
  std::mt19937 rng(25);
  const Esdf esdf = Esdf::compute(blockWorld(rng, 30, g));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    const mrpt::math::TPoint3D b{g.min.x + 4 * u(rng), g.min.y + 4 * u(rng), g.min.z + 2 * u(rng)};
    mrpt::math::TPoint3D a{b.x + 1e-16 * (n % 3 - 1), b.y + 3 * u(rng) - 1.5, b.z + 1.5 * u(rng)};
    if (n % 2) std::swap(a.x, a.z);
    ASSERT_EQ(visibility(esdf, a, b), visibilityReference(esdf, a, b))
        << a.asString() << " -> " << b.asString();
  }
  // The ray of the original report, on its own.
  const mrpt::math::TPoint3D a{0.50000000000000011, -0.3, 1}, b{0.5, -1.8, 0.29999999999999999};
  EXPECT_EQ(visibility(esdf, a, b), visibilityReference(esdf, a, b));
}

}  // namespace
}  // namespace cinechaser
