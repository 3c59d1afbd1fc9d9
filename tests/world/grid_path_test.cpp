// findGridPath: A* on a 2D passability mask against Dijkstra by brute force on random masks
// (same cost with and without corner cutting, every step legal), unreachable goals, and the
// precondition errors.
#include <cinechaser/world/GridPath.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace cinechaser {
namespace {

constexpr double kCostTol = 1e-9;  // [-] path costs compared in units of step_cost

using Cell = std::pair<int, int>;

PassabilityMask randomMask(int nx, int ny, double blocked_share, std::mt19937& rng) {
  PassabilityMask m{nx, ny, std::vector<std::uint8_t>(static_cast<std::size_t>(nx) * ny)};
  std::bernoulli_distribution blocked(blocked_share);
  for (auto& p : m.passable) p = !blocked(rng);
  return m;
}

bool legalStep(const PassabilityMask& m, Cell a, Cell b, bool cut_corners) {
  const int di = b.first - a.first, dj = b.second - a.second;
  if (std::abs(di) > 1 || std::abs(dj) > 1 || (di == 0 && dj == 0)) return false;
  if (!m.passableAt(b.first, b.second)) return false;
  if (di != 0 && dj != 0 && !cut_corners)
    return m.passableAt(a.first + di, a.second) && m.passableAt(a.first, a.second + dj);
  return true;
}

/// Least cost from `from` to every cell by Dijkstra with a linear scan (the reference).
std::vector<double> dijkstra(const PassabilityMask& m, Cell from, bool cut_corners) {
  const std::size_t n = m.passable.size();
  std::vector<double> d(n, std::numeric_limits<double>::infinity());
  std::vector<bool> done(n, false);
  d[from.first + m.nx * from.second] = 0;
  for (;;) {
    std::size_t u = n;
    for (std::size_t k = 0; k < n; ++k)
      if (!done[k] && std::isfinite(d[k]) && (u == n || d[k] < d[u])) u = k;
    if (u == n) return d;
    done[u] = true;
    const Cell a{static_cast<int>(u % m.nx), static_cast<int>(u / m.nx)};
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const Cell b{a.first + di, a.second + dj};
        if (!legalStep(m, a, b, cut_corners)) continue;
        const std::size_t v = b.first + m.nx * b.second;
        d[v] = std::min(d[v], d[u] + std::hypot(di, dj));
      }
  }
}

double pathCost(const std::vector<Cell>& path) {
  double c = 0;
  for (std::size_t k = 1; k < path.size(); ++k)
    c += std::hypot(path[k].first - path[k - 1].first, path[k].second - path[k - 1].second);
  return c;
}

TEST(FindGridPath, OptimalAgainstDijkstraOnRandomMasks) {
  std::mt19937 rng(3);
  int reachable = 0, unreachable = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const PassabilityMask m = randomMask(14, 11, 0.3, rng);
    std::uniform_int_distribution<int> ui(0, m.nx - 1), uj(0, m.ny - 1);
    const Cell from{ui(rng), uj(rng)}, to{ui(rng), uj(rng)};
    for (const bool cut : {false, true})
      for (const auto h :
           {GridPathOptions::Heuristic::kOctile, GridPathOptions::Heuristic::kEuclidean}) {
        SCOPED_TRACE("trial " + std::to_string(trial) + (cut ? " cut" : " no cut") +
                     (h == GridPathOptions::Heuristic::kOctile ? " octile" : " euclidean"));
        GridPathOptions o;
        o.cut_corners = cut;
        o.heuristic = h;
        o.step_cost = 0.2;
        const auto path = findGridPath(m, from, to, o);
        const double best = dijkstra(m, from, cut)[to.first + m.nx * to.second];
        if (!std::isfinite(best)) {
          EXPECT_TRUE(path.empty());
          ++unreachable;
          continue;
        }
        ++reachable;
        ASSERT_FALSE(path.empty());
        EXPECT_EQ(path.front(), from);
        EXPECT_EQ(path.back(), to);
        for (std::size_t k = 1; k < path.size(); ++k)
          ASSERT_TRUE(legalStep(m, path[k - 1], path[k], cut)) << "step " << k;
        EXPECT_NEAR(pathCost(path), best, kCostTol);
      }
  }
  EXPECT_GT(reachable, 100);  // both outcomes are exercised
  EXPECT_GT(unreachable, 4);
}

TEST(FindGridPath, CornerCuttingOnlyWhenAllowed) {
  // 1 0
  // 0 1   (row j = 0 at the bottom): the two passable cells touch at a corner only.
  const PassabilityMask m{2, 2, {1, 0, 0, 1}};
  EXPECT_TRUE(findGridPath(m, {0, 0}, {1, 1}).empty());
  GridPathOptions cut;
  cut.cut_corners = true;
  EXPECT_EQ(findGridPath(m, {0, 0}, {1, 1}, cut), (std::vector<Cell>{{0, 0}, {1, 1}}));
  EXPECT_EQ(findGridPath(m, {0, 0}, {0, 0}), (std::vector<Cell>{{0, 0}}));
}

TEST(FindGridPath, BrokenPreconditionsThrow) {
  const PassabilityMask m{3, 2, std::vector<std::uint8_t>(6, 1)};
  EXPECT_THROW(findGridPath(m, {-1, 0}, {1, 1}), std::invalid_argument);
  EXPECT_THROW(findGridPath(m, {0, 0}, {3, 1}), std::invalid_argument);
  EXPECT_THROW(findGridPath(PassabilityMask{3, 2, std::vector<std::uint8_t>(5, 1)}, {0, 0}, {1, 1}),
               std::invalid_argument);
  GridPathOptions o;
  o.step_cost = 0;
  EXPECT_THROW(findGridPath(m, {0, 0}, {1, 1}, o), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
