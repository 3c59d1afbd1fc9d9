#include <cinechaser/world/IncrementalEsdf.h>
#include <gtest/gtest.h>

#include <cmath>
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

/// A random change: a box of cells set to one state (anywhere, or touching the grid's faces),
/// or scattered single cells.
std::vector<CellChange> randomChange(std::mt19937& rng, const GridGeometry& g) {
  std::vector<CellChange> out;
  std::uniform_int_distribution<int> state(0, 2), shape(0, 3);
  const int kind = shape(rng);
  if (kind == 0) {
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
    if (kind == 3) {  // on a face of the grid along this axis, either end
      const int len = hi[a] - lo[a];
      lo[a] = std::bernoulli_distribution(0.5)(rng) ? 0 : n[a] - 1 - len;
      hi[a] = lo[a] + len;
    }
  }
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) out.push_back({i, j, k, cell});
  return out;
}

/// The change that restores the cells `change` touches to their states in `grid`.
std::vector<CellChange> inverseOf(const std::vector<CellChange>& change,
                                  const OccupancyGrid& grid) {
  std::vector<CellChange> out;
  for (auto it = change.rbegin(); it != change.rend(); ++it)
    out.push_back({it->i, it->j, it->k, grid.cell(it->i, it->j, it->k)});
  return out;
}

void expectEqualToRebuild(const IncrementalEsdf& inc, const EsdfOptions& o, int step) {
  const Esdf full = Esdf::compute(inc.grid(), o);
  ASSERT_EQ(full.data().size(), inc.field().data().size());
  for (std::size_t i = 0; i < full.data().size(); ++i)
    ASSERT_EQ(inc.field().data()[i], full.data()[i]) << "step " << step << ", cell " << i;
}

using GridCase = std::tuple<int, int, int, double, unsigned>;  // nx, ny, nz, fill, seed

class IncrementalEsdfRandom : public ::testing::TestWithParam<std::tuple<GridCase, double>> {};

/// 40 random changes (every fourth one undone) on a random grid, the field compared with a full
/// rebuild after each.
void checkRandomChanges(const GridCase& grid_case, const EsdfOptions& o) {
  const auto [nx, ny, nz, fill, seed] = grid_case;
  std::mt19937 rng(seed);
  IncrementalEsdf inc(randomGrid(rng, nx, ny, nz, fill), o);
  expectEqualToRebuild(inc, o, -1);
  for (int step = 0; step < 40; ++step) {
    const Esdf before = inc.field();
    const OccupancyGrid grid_before = inc.grid();
    const std::vector<CellChange> change = randomChange(rng, inc.grid().geometry());
    const EsdfUpdateStats st = inc.update(change);
    expectEqualToRebuild(inc, o, step);
    std::size_t changed = 0;
    for (std::size_t i = 0; i < before.data().size(); ++i)
      changed += before.data()[i] != inc.field().data()[i];
    EXPECT_EQ(st.changed_cells, changed) << "step " << step;
    if (step % 4 == 3) {  // and back: the field before the change, exactly
      inc.update(inverseOf(change, grid_before));
      ASSERT_EQ(inc.grid().data(), grid_before.data()) << "step " << step;
      for (std::size_t i = 0; i < before.data().size(); ++i)
        ASSERT_EQ(inc.field().data()[i], before.data()[i]) << "step " << step << ", cell " << i;
    }
  }
}

TEST_P(IncrementalEsdfRandom, EqualsAFullRebuildAfterEveryChange) {
  EsdfOptions o;
  o.max_distance = std::get<1>(GetParam());
  checkRandomChanges(std::get<0>(GetParam()), o);
}

/// (outside cap, inside cap) [m]: the outside cap's windows wider, narrower, or both capped.
using CapPair = std::pair<double, double>;
class IncrementalEsdfInsideCap : public ::testing::TestWithParam<std::tuple<GridCase, CapPair>> {};

TEST_P(IncrementalEsdfInsideCap, EqualsAFullRebuildAfterEveryChange) {
  EsdfOptions o;
  o.max_distance = std::get<1>(GetParam()).first;
  o.max_inside_distance = std::get<1>(GetParam()).second;
  checkRandomChanges(std::get<0>(GetParam()), o);
}

// Caps from below one cell (every distance is the cap) to beyond the grid (no cap), at 0.1 m.
INSTANTIATE_TEST_SUITE_P(
    RandomWorlds, IncrementalEsdfRandom,
    ::testing::Combine(::testing::Values(GridCase(14, 11, 9, 0.05, 1u), GridCase(9, 16, 7, 0.3, 2u),
                                         GridCase(20, 1, 6, 0.1, 3u), GridCase(7, 8, 1, 0.2, 4u),
                                         GridCase(10, 10, 10, 0.0, 5u), GridCase(6, 5, 4, 0.95, 6u),
                                         GridCase(24, 18, 12, 0.02, 7u)),
                       ::testing::Values(0.05, 0.1, 0.15, 0.3, 0.7, 1e3)));

INSTANTIATE_TEST_SUITE_P(
    RandomWorlds, IncrementalEsdfInsideCap,
    ::testing::Combine(
        ::testing::Values(GridCase(14, 11, 9, 0.05, 1u), GridCase(9, 16, 7, 0.3, 2u),
                          GridCase(20, 1, 6, 0.1, 3u), GridCase(7, 8, 1, 0.2, 4u),
                          GridCase(6, 5, 4, 0.95, 6u), GridCase(24, 18, 12, 0.02, 7u),
                          GridCase(22, 15, 10, 0.6, 8u), GridCase(25, 9, 13, 0.8, 9u)),
        ::testing::Values(CapPair(0.3, 0.1), CapPair(0.7, 0.15), CapPair(1e3, 0.2),
                          CapPair(0.05, 0.4), CapPair(0.2, 1e3), CapPair(0.45, 0.05))));

/// A change over many neighbouring lines: x-spans of up to the whole grid's width (both x edges),
/// or cells scattered along one x-row with gaps.
std::vector<CellChange> wideChange(std::mt19937& rng, const GridGeometry& g) {
  std::vector<CellChange> out;
  const auto uniform = [&](int lo, int hi) {
    return std::uniform_int_distribution<int>(lo, hi)(rng);
  };
  const auto cell = static_cast<OccupancyGrid::Cell>(uniform(0, 2));
  const int j0 = uniform(0, g.ny - 1), k0 = uniform(0, g.nz - 1);
  if (uniform(0, 2) == 0) {
    for (int i = 0; i < g.nx; ++i)
      if (uniform(0, 3) == 0) out.push_back({i, j0, k0, cell});
    return out;
  }
  const int i0 = uniform(0, 1) ? 0 : uniform(0, g.nx - 1);
  const int i1 = uniform(0, 1) ? g.nx - 1 : uniform(i0, g.nx - 1);
  const int j1 = std::min(g.ny - 1, j0 + uniform(0, 3)),
            k1 = std::min(g.nz - 1, k0 + uniform(0, 3));
  for (int k = k0; k <= k1; ++k)
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) out.push_back({i, j, k, cell});
  return out;
}

class IncrementalEsdfWideChanges : public ::testing::TestWithParam<std::tuple<GridCase, CapPair>> {
};

TEST_P(IncrementalEsdfWideChanges, EqualsAFullRebuildAfterEveryChange) {
  const auto [nx, ny, nz, fill, seed] = std::get<0>(GetParam());
  EsdfOptions o;
  o.max_distance = std::get<1>(GetParam()).first;
  o.max_inside_distance = std::get<1>(GetParam()).second;
  std::mt19937 rng(seed);
  IncrementalEsdf inc(randomGrid(rng, nx, ny, nz, fill), o);
  for (int step = 0; step < 30; ++step) {
    const Esdf before = inc.field();
    const EsdfUpdateStats st = inc.update(wideChange(rng, inc.grid().geometry()));
    expectEqualToRebuild(inc, o, step);
    std::size_t changed = 0;
    for (std::size_t i = 0; i < before.data().size(); ++i)
      changed += before.data()[i] != inc.field().data()[i];
    EXPECT_EQ(st.changed_cells, changed) << "step " << step;
  }
}

// Grids from 1 to 50 cells wide.
INSTANTIATE_TEST_SUITE_P(RandomWorlds, IncrementalEsdfWideChanges,
                         ::testing::Combine(::testing::Values(GridCase(37, 13, 11, 0.05, 21u),
                                                              GridCase(16, 9, 8, 0.3, 22u),
                                                              GridCase(17, 12, 10, 0.6, 23u),
                                                              GridCase(1, 14, 9, 0.2, 24u),
                                                              GridCase(50, 7, 6, 0.02, 25u),
                                                              GridCase(33, 1, 12, 0.1, 26u)),
                                            ::testing::Values(CapPair(0.3, 0.3), CapPair(0.7, 0.15),
                                                              CapPair(1e3, 1e3), CapPair(0.05, 0.4),
                                                              CapPair(0.45, 0.05))));

TEST(IncrementalEsdf, ACappedUpdateTouchesOnlyTheChangeBoxGrownByTheCap) {
  // 80 x 70 x 40 cells of 0.1 m, sparse random obstacles, cap 0.35 m (c = 4 cells): for random
  // small changes, the distances that change lie in the change box grown by c, and each pass
  // transforms only windows around it.
  std::mt19937 rng(11);
  constexpr double kCap = 0.35;
  IncrementalEsdf inc(randomGrid(rng, 80, 70, 40, 0.02), EsdfOptions{kCap, 1});
  const GridGeometry& g = inc.grid().geometry();
  const int c = static_cast<int>(std::ceil(kCap / g.resolution - 1e-9));
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int step = 0; step < 30; ++step) {
    std::vector<CellChange> change;
    while (change.empty() || change.size() > 125) change = randomChange(rng, g);
    int lo[3] = {n[0], n[1], n[2]}, hi[3] = {-1, -1, -1};
    for (const auto& ch : change) {
      if (inc.grid().occupied(ch.i, ch.j, ch.k) == (ch.cell == OccupancyGrid::kOccupied)) continue;
      const int v[3] = {ch.i, ch.j, ch.k};
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
    }
    const Esdf before = inc.field();
    const EsdfUpdateStats st = inc.update(change);
    if (hi[0] < 0) {  // no cell changed kind
      EXPECT_EQ(st.recomputedCells(), 0u);
      continue;
    }
    // Pass p transforms, on the lines through the box its input changed in, windows of that
    // box grown by 2c along the line; pass 1's box is the change's, pass 2's and 3's are grown
    // by c along the axes already passed.
    const auto span = [&](int a, int grow) {
      return static_cast<std::size_t>(std::min(hi[a] - lo[a] + 1 + 2 * grow, n[a]));
    };
    EXPECT_LE(st.row_cells, span(0, 2 * c) * span(1, 0) * span(2, 0)) << "step " << step;
    EXPECT_LE(st.column_cells, span(0, c) * span(1, 2 * c) * span(2, 0)) << "step " << step;
    EXPECT_LE(st.pillar_cells, span(0, c) * span(1, c) * span(2, 2 * c)) << "step " << step;
    EXPECT_LT(st.recomputedCells(), g.size() / 4) << "step " << step;
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          if (before.cellDistance(i, j, k) == inc.field().cellDistance(i, j, k)) continue;
          const int v[3] = {i, j, k};
          for (int a = 0; a < 3; ++a)
            ASSERT_TRUE(v[a] >= lo[a] - c && v[a] <= hi[a] + c)
                << "step " << step << ": cell " << i << "," << j << "," << k
                << " changed outside the change box grown by " << c;
        }
    expectEqualToRebuild(inc, EsdfOptions{kCap, 1}, step);
  }
}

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
