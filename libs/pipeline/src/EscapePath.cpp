#include "EscapePath.h"

#include <cinechaser/world/SegmentClearance.h>

#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace cinechaser {

std::vector<Eigen::Vector3d> escapePath(const Esdf& esdf, const Eigen::Vector3d& start,
                                        const EscapeSearch& search) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto phiAt = [&](const Eigen::Vector3d& q) { return esdf.distance({q.x(), q.y(), q.z()}); };
  const double phi0 = phiAt(start);
  if (!(search.step > 0) || !(search.radius >= search.step) || !(phi0 >= search.level)) return {};
  auto isGoal = [&](const Eigen::Vector3d& q, double phi) {
    return phi >= search.goal && (!search.accept || search.accept(q));
  };
  if (isGoal(start, phi0)) return {start};
  const int R = static_cast<int>(std::ceil(search.radius / search.step));
  const int W = 2 * R + 1;
  const auto cells = static_cast<std::size_t>(W) * W * W;
  auto index = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(k + R) * W + (j + R)) * W + (i + R);
  };
  auto point = [&](std::size_t n) {
    const int i = static_cast<int>(n % W) - R, j = static_cast<int>((n / W) % W) - R,
              k = static_cast<int>(n / (static_cast<std::size_t>(W) * W)) - R;
    return Eigen::Vector3d(start + search.step * Eigen::Vector3d(i, j, k));
  };
  std::vector<double> cost(cells, kInf), phi(cells, std::numeric_limits<double>::quiet_NaN());
  std::vector<std::size_t> parent(cells, cells);
  using Entry = std::pair<double, std::size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const std::size_t origin = index(0, 0, 0);
  cost[origin] = 0;
  phi[origin] = phi0;
  open.push({0.0, origin});
  std::size_t reached = cells, expanded = 0;
  while (!open.empty() && expanded < search.max_expansions) {
    const auto [c, n] = open.top();
    open.pop();
    if (c > cost[n]) continue;
    ++expanded;
    const Eigen::Vector3d a = point(n);
    if (isGoal(a, phi[n])) {
      reached = n;
      break;
    }
    const int i = static_cast<int>(n % W) - R, j = static_cast<int>((n / W) % W) - R,
              k = static_cast<int>(n / (static_cast<std::size_t>(W) * W)) - R;
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          if ((di == 0 && dj == 0 && dk == 0) || std::abs(i + di) > R || std::abs(j + dj) > R ||
              std::abs(k + dk) > R)
            continue;
          const std::size_t m = index(i + di, j + dj, k + dk);
          const double len = search.step * std::sqrt(double(di * di + dj * dj + dk * dk));
          if (c + len >= cost[m]) continue;
          const Eigen::Vector3d b = point(m);
          if (!esdf.contains({b.x(), b.y(), b.z()})) continue;
          if (std::isnan(phi[m])) phi[m] = phiAt(b);
          if (!(phi[m] >= search.level) ||
              !segmentIsClear(esdf, a, b, search.level, phi[n], phi[m]))
            continue;
          cost[m] = c + len;
          parent[m] = n;
          open.push({cost[m], m});
        }
  }
  if (reached == cells) return {};
  std::vector<std::size_t> chain;
  for (std::size_t n = reached; n != cells; n = parent[n]) chain.push_back(n);
  std::vector<Eigen::Vector3d> lattice;
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) lattice.push_back(point(*it));
  // Straighten: from each kept vertex, the farthest later vertex whose chord stays clear.
  std::vector<Eigen::Vector3d> path{lattice.front()};
  for (std::size_t a = 0; a + 1 < lattice.size();) {
    std::size_t b = lattice.size() - 1;
    while (b > a + 1 &&
           !segmentIsClear(esdf, lattice[a], lattice[b], search.level,
                           phi[chain[chain.size() - 1 - a]], phi[chain[chain.size() - 1 - b]]))
      --b;
    path.push_back(lattice[b]);
    a = b;
  }
  return path;
}

}  // namespace cinechaser
