#include <cinechaser/world/GridPath.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>

namespace cinechaser {
namespace {

std::string cellText(std::pair<int, int> c) {
  return "(" + std::to_string(c.first) + ", " + std::to_string(c.second) + ")";
}

}  // namespace

std::vector<std::pair<int, int>> findGridPath(const PassabilityMask& mask, std::pair<int, int> from,
                                              std::pair<int, int> to,
                                              const GridPathOptions& options) {
  if (mask.nx < 0 || mask.ny < 0 ||
      mask.passable.size() != static_cast<std::size_t>(mask.nx) * static_cast<std::size_t>(mask.ny))
    throw std::invalid_argument("findGridPath: mask of " + std::to_string(mask.nx) + " x " +
                                std::to_string(mask.ny) + " cells has " +
                                std::to_string(mask.passable.size()) + " values");
  if (!mask.inside(from.first, from.second) || !mask.inside(to.first, to.second))
    throw std::invalid_argument(
        "findGridPath: cell " + cellText(mask.inside(from.first, from.second) ? to : from) +
        " is outside the " + std::to_string(mask.nx) + " x " + std::to_string(mask.ny) + " grid");
  if (!(options.step_cost > 0))
    throw std::invalid_argument("findGridPath: step_cost " + std::to_string(options.step_cost) +
                                " is not > 0");

  const int nx = mask.nx;
  auto at = [nx](int i, int j) {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j;
  };
  const std::size_t n = mask.passable.size();
  const double step = options.step_cost;
  std::vector<double> g(n, std::numeric_limits<double>::infinity());
  std::vector<std::int64_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  auto h = [&](int i, int j) {
    if (options.heuristic == GridPathOptions::Heuristic::kEuclidean)
      return std::hypot(i - to.first, j - to.second) * step;
    const double dx = std::abs(i - to.first), dy = std::abs(j - to.second);
    return (std::max(dx, dy) + (std::sqrt(2.0) - 1) * std::min(dx, dy)) * step;
  };
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const std::size_t start = at(from.first, from.second), goal = at(to.first, to.second);
  g[start] = 0;
  open.push({h(from.first, from.second), start});
  while (!open.empty()) {
    const std::size_t cur = open.top().second;
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    if (cur == goal) break;
    const int ci = static_cast<int>(cur % nx), cj = static_cast<int>(cur / nx);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0) continue;
        const int a = ci + di, b = cj + dj;
        if (!mask.passableAt(a, b)) continue;
        if (!options.cut_corners && di != 0 && dj != 0 &&
            (!mask.passableAt(ci + di, cj) || !mask.passableAt(ci, cj + dj)))
          continue;
        const std::size_t nb = at(a, b);
        const double cost = g[cur] + ((di != 0 && dj != 0) ? std::sqrt(2.0) : 1.0) * step;
        if (cost < g[nb]) {
          g[nb] = cost;
          parent[nb] = static_cast<std::int64_t>(cur);
          open.push({cost + h(a, b), nb});
        }
      }
  }
  std::vector<std::pair<int, int>> cells;
  if (!closed[goal]) return cells;
  for (std::int64_t c = static_cast<std::int64_t>(goal); c >= 0;
       c = parent[static_cast<std::size_t>(c)])
    cells.push_back({static_cast<int>(c % nx), static_cast<int>(c / nx)});
  std::reverse(cells.begin(), cells.end());
  return cells;
}

}  // namespace cinechaser
