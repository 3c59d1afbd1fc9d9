#include <cinechaser/world/IncrementalEsdf.h>
#include <gtest/gtest.h>

#include <random>

namespace cinechaser {
namespace {

OccupancyGrid randomGrid(std::mt19937& rng, int nx, int ny, int nz, double fill) {
  GridGeometry g;
  g.min = {-1.0, 0.5, -0.2};
  g.resolution = 0.1;
  g.nx = nx, g.ny = ny, g.nz = nz;
  OccupancyGrid grid(g);
  std::bernoulli_distribution occ(fill);
  std::uniform_int_distribution<int> kind(0, 2);
  for (std::size_t i = 0; i < g.size(); ++i)
    grid.setCellAtIndex(i, occ(rng)
                               ? OccupancyGrid::kOccupied
                               : (kind(rng) == 2 ? OccupancyGrid::kUnknown : OccupancyGrid::kFree));
  return grid;
}

/// A random change: a box of cells set to one state, or scattered single cells.
std::vector<CellChange> randomChange(std::mt19937& rng, const GridGeometry& g) {
  std::vector<CellChange> out;
  std::uniform_int_distribution<int> state(0, 2), shape(0, 2);
  if (shape(rng) == 0) {
    std::uniform_int_distribution<int> n(1, 6);
    const int count = n(rng);
    for (int c = 0; c < count; ++c)
      out.push_back({std::uniform_int_distribution<int>(0, g.nx - 1)(rng),
                     std::uniform_int_distribution<int>(0, g.ny - 1)(rng),
                     std::uniform_int_distribution<int>(0, g.nz - 1)(rng),
                     static_cast<OccupancyGrid::Cell>(state(rng))});
    return out;
  }
  const auto cell = static_cast<OccupancyGrid::Cell>(state(rng));
  int lo[3], hi[3];
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::uniform_int_distribution<int>(0, n[a] - 1)(rng);
    hi[a] = std::min(n[a] - 1, lo[a] + std::uniform_int_distribution<int>(0, 4)(rng));
  }
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) out.push_back({i, j, k, cell});
  return out;
}

void expectEqualToRebuild(const IncrementalEsdf& inc, const EsdfOptions& o, int step) {
  const Esdf full = Esdf::compute(inc.grid(), o);
  ASSERT_EQ(full.data().size(), inc.field().data().size());
  for (std::size_t i = 0; i < full.data().size(); ++i)
    ASSERT_EQ(inc.field().data()[i], full.data()[i]) << "step " << step << ", cell " << i;
}

class IncrementalEsdfRandom
    : public ::testing::TestWithParam<std::tuple<int, int, int, double, unsigned>> {};

TEST_P(IncrementalEsdfRandom, EqualsAFullRebuildAfterEveryChange) {
  const auto [nx, ny, nz, fill, seed] = GetParam();
  std::mt19937 rng(seed);
  EsdfOptions o;
  o.max_distance = 1e3;
  IncrementalEsdf inc(randomGrid(rng, nx, ny, nz, fill), o);
  expectEqualToRebuild(inc, o, -1);
  for (int step = 0; step < 40; ++step) {
    const Esdf before = inc.field();
    const EsdfUpdateStats st = inc.update(randomChange(rng, inc.grid().geometry()));
    expectEqualToRebuild(inc, o, step);
    std::size_t changed = 0;
    for (std::size_t i = 0; i < before.data().size(); ++i)
      changed += before.data()[i] != inc.field().data()[i];
    EXPECT_EQ(st.changed_cells, changed) << "step " << step;
  }
}

INSTANTIATE_TEST_SUITE_P(
    RandomWorlds, IncrementalEsdfRandom,
    ::testing::Values(std::make_tuple(14, 11, 9, 0.05, 1u), std::make_tuple(9, 16, 7, 0.3, 2u),
                      std::make_tuple(20, 1, 6, 0.1, 3u), std::make_tuple(7, 8, 1, 0.2, 4u),
                      std::make_tuple(10, 10, 10, 0.0, 5u), std::make_tuple(6, 5, 4, 0.95, 6u)));

TEST(IncrementalEsdf, ALocalChangeRecomputesOnlyLocalLines) {
  // A 100 x 100 x 20 world with a wall every 10 cells along x: a new obstacle between two
  // walls changes distances only between them, and only the lines through that region are
  // recomputed.
  GridGeometry g;
  g.nx = 100, g.ny = 100, g.nz = 20;
  OccupancyGrid grid(g);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; i += 10) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
  EsdfOptions o;
  o.threads = 1;
  IncrementalEsdf inc(grid, o);
  const EsdfUpdateStats st = inc.update({{45, 50, 10, OccupancyGrid::kOccupied}});
  expectEqualToRebuild(inc, o, 0);
  EXPECT_EQ(st.flipped_cells, 1u);
  EXPECT_EQ(st.rows, 1u);
  EXPECT_GT(st.changed_cells, 0u);
  // Changes stay strictly between the walls at x = 40 and x = 50.
  EXPECT_LE(st.columns, 9u);
  EXPECT_LE(st.pillars, 9u * 11u);
  const EsdfUpdateStats none = inc.update({{45, 50, 10, OccupancyGrid::kOccupied}});
  EXPECT_EQ(none.rows, 0u);
  EXPECT_EQ(none.changed_cells, 0u);
}

TEST(IncrementalEsdf, RejectsCellsOutsideTheGridAndChangesNothing) {
  GridGeometry g;
  g.nx = 4, g.ny = 4, g.nz = 4;
  IncrementalEsdf inc{OccupancyGrid(g)};
  EXPECT_THROW(inc.update({{1, 1, 1, OccupancyGrid::kOccupied}, {4, 0, 0, OccupancyGrid::kFree}}),
               std::invalid_argument);
  EXPECT_FALSE(inc.grid().occupied(1, 1, 1));
  EXPECT_THROW(inc.update({{0, 0, 0, static_cast<OccupancyGrid::Cell>(7)}}), std::invalid_argument);
  EXPECT_THROW(IncrementalEsdf{OccupancyGrid()}, std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
