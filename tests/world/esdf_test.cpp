#include <ceres/jet.h>
#include <cinechaser/world/Esdf.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace cinechaser {
namespace {

constexpr double kExact = 1e-5;   // [m] float storage of exact distances
constexpr double kFdTol = 1e-5;   // gradient vs central differences
constexpr double kFdStep = 1e-6;  // [m]

OccupancyGrid randomGrid(std::mt19937& rng, int nx, int ny, int nz, double fill, double res = 0.1) {
  GridGeometry g;
  g.min = {-0.3, 0.2, -0.1};
  g.resolution = res;
  g.nx = nx, g.ny = ny, g.nz = nz;
  OccupancyGrid grid(g);
  std::bernoulli_distribution occ(fill);
  for (std::size_t i = 0; i < g.size(); ++i)
    grid.setCellAtIndex(i, occ(rng) ? OccupancyGrid::kOccupied : OccupancyGrid::kFree);
  return grid;
}

double bruteForce(const OccupancyGrid& grid, int i, int j, int k) {
  const auto& g = grid.geometry();
  const bool self_occ = grid.occupied(i, j, k);
  double best = std::numeric_limits<double>::infinity();
  for (int c = 0; c < g.nz; ++c)
    for (int b = 0; b < g.ny; ++b)
      for (int a = 0; a < g.nx; ++a)
        if (grid.occupied(a, b, c) != self_occ)
          best = std::min(
              best, std::sqrt(double((a - i) * (a - i) + (b - j) * (b - j) + (c - k) * (c - k))));
  return (self_occ ? -1.0 : 1.0) * best * g.resolution;
}

class EsdfBruteForce
    : public ::testing::TestWithParam<std::tuple<int, int, int, double, unsigned>> {};

TEST_P(EsdfBruteForce, ExactAtVoxelCentres) {
  const auto [nx, ny, nz, fill, seed] = GetParam();
  std::mt19937 rng(seed);
  const OccupancyGrid grid = randomGrid(rng, nx, ny, nz, fill);
  EsdfOptions opts;
  opts.max_distance = 1e3;
  const Esdf esdf = Esdf::compute(grid, opts);
  const bool any_occ = grid.countOccupied() > 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double expected = any_occ ? bruteForce(grid, i, j, k) : opts.max_distance;
        const double bounded = std::isfinite(expected) ? expected : -opts.max_distance;
        ASSERT_NEAR(esdf.cellDistance(i, j, k), bounded, kExact * std::max(1.0, std::abs(bounded)))
            << "cell " << i << "," << j << "," << k;
      }
}

INSTANTIATE_TEST_SUITE_P(
    RandomWorlds, EsdfBruteForce,
    ::testing::Values(std::make_tuple(9, 7, 5, 0.05, 1u), std::make_tuple(12, 11, 10, 0.02, 2u),
                      std::make_tuple(10, 10, 10, 0.3, 3u), std::make_tuple(1, 13, 6, 0.1, 4u),
                      std::make_tuple(17, 1, 1, 0.2, 5u), std::make_tuple(6, 6, 6, 0.0, 6u),
                      std::make_tuple(5, 4, 3, 1.0, 7u), std::make_tuple(20, 3, 8, 0.01, 8u),
                      // Dense and mixed worlds: long runs of both kinds on every axis.
                      std::make_tuple(23, 17, 9, 0.5, 9u), std::make_tuple(31, 5, 12, 0.7, 10u),
                      std::make_tuple(8, 29, 14, 0.15, 11u),
                      std::make_tuple(13, 13, 13, 0.9, 12u)));

TEST(Esdf, CapAppliesToBothSigns) {
  GridGeometry g;
  g.nx = 40, g.ny = 1, g.nz = 1, g.resolution = 0.5;
  OccupancyGrid grid(g);
  for (int i = 0; i < 20; ++i) grid.setCell(i, 0, 0, OccupancyGrid::kOccupied);
  EsdfOptions opts;
  opts.max_distance = 2.0;
  const Esdf esdf = Esdf::compute(grid, opts);
  EXPECT_FLOAT_EQ(esdf.cellDistance(0, 0, 0), -2.0f);
  EXPECT_FLOAT_EQ(esdf.cellDistance(19, 0, 0), -0.5f);
  EXPECT_FLOAT_EQ(esdf.cellDistance(20, 0, 0), 0.5f);
  EXPECT_FLOAT_EQ(esdf.cellDistance(39, 0, 0), 2.0f);
}

TEST(Esdf, InsideCapClampsOnlyTheNegativeSide) {
  // Against the uncapped field (itself checked against brute force above): each side is the
  // uncapped value clamped at its own cap, bit for bit, for inside caps below, equal to and
  // above the outside one.
  std::mt19937 rng(21);
  const std::pair<double, double> caps[] = {{0.3, 0.1},  {0.7, 0.05}, {0.25, 0.25},
                                            {0.15, 0.6}, {1e3, 0.2},  {0.35, 1e3}};
  for (const double fill : {0.1, 0.5, 0.85}) {
    const OccupancyGrid grid = randomGrid(rng, 19, 14, 11, fill);
    EsdfOptions uncapped;
    uncapped.max_distance = 1e3;
    const Esdf full = Esdf::compute(grid, uncapped);
    for (const auto& [outside, inside] : caps) {
      EsdfOptions o;
      o.max_distance = outside;
      o.max_inside_distance = inside;
      const Esdf e = Esdf::compute(grid, o);
      for (std::size_t n = 0; n < grid.data().size(); ++n) {
        const float v = full.data()[n];
        const float c = static_cast<float>(v < 0 ? inside : outside);
        const float expected = v < 0 ? (-v < c ? v : -c) : (v < c ? v : c);
        ASSERT_EQ(e.data()[n], expected)
            << "fill " << fill << ", caps " << outside << "/" << inside << ", cell " << n;
      }
    }
  }
}

TEST(Esdf, UnknownCellsAreNotObstacles) {
  GridGeometry g;
  g.nx = 5, g.ny = 1, g.nz = 1;
  OccupancyGrid grid(g, OccupancyGrid::kUnknown);
  grid.setCell(0, 0, 0, OccupancyGrid::kOccupied);
  const Esdf esdf = Esdf::compute(grid);
  EXPECT_NEAR(esdf.cellDistance(4, 0, 0), 0.4, kExact);
}

TEST(Esdf, InterpolationMatchesCentresAndIsContinuous) {
  std::mt19937 rng(11);
  const OccupancyGrid grid = randomGrid(rng, 8, 9, 7, 0.1);
  const Esdf esdf = Esdf::compute(grid);
  const auto& g = grid.geometry();
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        ASSERT_NEAR(esdf.distance(g.cellCenter(i, j, k)), esdf.cellDistance(i, j, k), kExact);
  // Continuity across a cell-centre plane.
  const auto c = g.cellCenter(3, 4, 3);
  EXPECT_NEAR(esdf.distance({c.x - 1e-9, c.y + 0.013, c.z + 0.021}),
              esdf.distance({c.x + 1e-9, c.y + 0.013, c.z + 0.021}), 1e-6);
}

TEST(Esdf, OutsideTheGridIsClampedToTheFaceValues) {
  std::mt19937 rng(12);
  const OccupancyGrid grid = randomGrid(rng, 6, 6, 6, 0.2);
  const Esdf esdf = Esdf::compute(grid);
  const auto& g = grid.geometry();
  const auto corner = g.cellCenter(0, 0, 0);
  EXPECT_DOUBLE_EQ(esdf.distance({corner.x - 5, corner.y - 5, corner.z - 5}),
                   esdf.cellDistance(0, 0, 0));
  const auto far = g.cellCenter(5, 5, 5);
  EXPECT_DOUBLE_EQ(esdf.distance({far.x + 7, far.y + 1, far.z + 100}), esdf.cellDistance(5, 5, 5));
  Eigen::Vector3d grad;
  esdf.distanceAndGradient({corner.x - 5, corner.y - 5, corner.z - 5}, &grad);
  EXPECT_EQ(grad.norm(), 0.0);
  EXPECT_FALSE(esdf.contains({corner.x - 5, corner.y, corner.z}));
  EXPECT_TRUE(esdf.contains(corner));
  // NaN queries never produce NaN.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isfinite(esdf.distance({nan, corner.y, corner.z})));
}

TEST(Esdf, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(13);
  const OccupancyGrid grid = randomGrid(rng, 12, 10, 9, 0.08);
  const Esdf esdf = Esdf::compute(grid);
  const auto& g = grid.geometry();
  const auto lo = g.cellCenter(0, 0, 0), hi = g.cellCenter(g.nx - 1, g.ny - 1, g.nz - 1);
  std::uniform_real_distribution<double> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
  for (int n = 0; n < 500; ++n) {
    const mrpt::math::TPoint3D p{ux(rng), uy(rng), uz(rng)};
    Eigen::Vector3d grad;
    const double v = esdf.distanceAndGradient(p, &grad);
    ASSERT_NEAR(v, esdf.distance(p), 1e-12);
    for (int a = 0; a < 3; ++a) {
      mrpt::math::TPoint3D pp = p, pm = p;
      pp[a] += kFdStep;
      pm[a] -= kFdStep;
      const double fd = (esdf.distance(pp) - esdf.distance(pm)) / (2 * kFdStep);
      ASSERT_NEAR(grad[a], fd, kFdTol) << "axis " << a << " at " << p.asString();
    }
  }
}

TEST(Esdf, CeresJetGradientEqualsAnalyticGradient) {
  std::mt19937 rng(14);
  const OccupancyGrid grid = randomGrid(rng, 8, 8, 8, 0.1);
  const Esdf esdf = Esdf::compute(grid);
  using J = ceres::Jet<double, 3>;
  const mrpt::math::TPoint3D p{0.11, 0.57, 0.33};
  const J q[3] = {J(p.x, 0), J(p.y, 1), J(p.z, 2)};
  const J r = esdf.distance<J>(q);
  Eigen::Vector3d grad;
  const double v = esdf.distanceAndGradient(p, &grad);
  EXPECT_NEAR(r.a, v, 1e-12);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(r.v[a], grad[a], 1e-12);
}

TEST(Esdf, RejectsBadArguments) {
  EXPECT_THROW(Esdf::compute(OccupancyGrid()), std::invalid_argument);
  GridGeometry g;
  g.nx = g.ny = g.nz = 2;
  EsdfOptions o;
  o.max_distance = 0;
  EXPECT_THROW(Esdf::compute(OccupancyGrid(g), o), std::invalid_argument);
  o.max_distance = 1;
  o.max_inside_distance = -0.5;
  EXPECT_THROW(Esdf::compute(OccupancyGrid(g), o), std::invalid_argument);
  o.max_inside_distance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Esdf::compute(OccupancyGrid(g), o), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser

namespace cinechaser {
namespace {

TEST(Esdf, ThreadCountDoesNotChangeTheResult) {
  std::mt19937 rng(15);
  const OccupancyGrid grid = randomGrid(rng, 37, 23, 19, 0.05);
  EsdfOptions one, many;
  one.threads = 1;
  many.threads = 3;
  const Esdf a = Esdf::compute(grid, one), b = Esdf::compute(grid, many);
  ASSERT_EQ(a.data().size(), b.data().size());
  for (std::size_t i = 0; i < a.data().size(); ++i) ASSERT_EQ(a.data()[i], b.data()[i]) << i;
}

}  // namespace
}  // namespace cinechaser
