#include <cinechaser/simulation/PlaybackFloorPath.h>
#include <cinechaser/world/GridPath.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cinechaser {
namespace {

/// The free slice as a 2D traversability mask with the obstacles grown by the clearance.
struct Slice {
  int nx = 0, ny = 0;
  double res = 0;
  double x0 = 0, y0 = 0, z = 0;
  std::vector<std::uint8_t> blocked;  // occupied or unknown
  PassabilityMask passable;           // free and >= clearance from every blocked cell

  std::size_t at(int i, int j) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j;
  }
  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny; }
  mrpt::math::TPoint3D centre(int i, int j) const {
    return {x0 + (i + 0.5) * res, y0 + (j + 0.5) * res, z};
  }
  std::pair<int, int> cellOf(double x, double y) const {
    return {static_cast<int>(std::floor((x - x0) / res)),
            static_cast<int>(std::floor((y - y0) / res))};
  }
  bool passableAt(double x, double y) const {
    const auto [i, j] = cellOf(x, y);
    return passable.passableAt(i, j);
  }
  /// Every point of the segment, sampled at a quarter cell, lies in a passable cell.
  bool segmentPassable(const mrpt::math::TPoint3D& a, const mrpt::math::TPoint3D& b) const {
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int n = std::max(1, static_cast<int>(std::ceil(len / (0.25 * res))));
    for (int s = 0; s <= n; ++s) {
      const double u = static_cast<double>(s) / n;
      if (!passableAt(a.x + u * (b.x - a.x), a.y + u * (b.y - a.y))) return false;
    }
    return true;
  }
  /// [m] distance from (x, y) to the nearest blocked cell centre, searched up to `cap`.
  double clearanceAt(double x, double y, double cap) const {
    const auto [ci, cj] = cellOf(x, y);
    const int w = static_cast<int>(std::ceil(cap / res)) + 1;
    double best = cap;
    for (int j = cj - w; j <= cj + w; ++j)
      for (int i = ci - w; i <= ci + w; ++i) {
        if (!inside(i, j) || !blocked[at(i, j)]) continue;
        const auto c = centre(i, j);
        best = std::min(best, std::hypot(c.x - x, c.y - y));
      }
    return best;
  }
};

Slice makeSlice(const OccupancyGrid& grid, int k, double clearance) {
  const GridGeometry& g = grid.geometry();
  Slice s;
  s.nx = g.nx;
  s.ny = g.ny;
  s.res = g.resolution;
  s.x0 = g.min.x;
  s.y0 = g.min.y;
  s.z = g.cellCenter(0, 0, k).z;
  s.blocked.assign(static_cast<std::size_t>(s.nx) * s.ny, 0);
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i)
      s.blocked[s.at(i, j)] = grid.cell(i, j, k) != OccupancyGrid::kFree;
  s.passable = {s.nx, s.ny, std::vector<std::uint8_t>(s.blocked.size(), 1)};
  const int r = static_cast<int>(std::ceil(clearance / s.res));
  for (int j = 0; j < s.ny; ++j)
    for (int i = 0; i < s.nx; ++i) {
      if (!s.blocked[s.at(i, j)]) continue;
      for (int dj = -r; dj <= r; ++dj)
        for (int di = -r; di <= r; ++di) {
          const int a = i + di, b = j + dj;
          if (s.inside(a, b) && ((di == 0 && dj == 0) || std::hypot(di, dj) * s.res < clearance))
            s.passable.passable[s.at(a, b)] = 0;
        }
    }
  return s;
}

std::string pointText(const mrpt::math::TPoint3D& p) {
  std::ostringstream os;
  os << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return os.str();
}

}  // namespace

const char* toString(FloorPathResult::Status s) {
  switch (s) {
    case FloorPathResult::Status::kOk:
      return "ok";
    case FloorPathResult::Status::kBlockedWaypoint:
      return "blocked_waypoint";
    case FloorPathResult::Status::kNoPath:
      return "no_path";
  }
  return "?";
}

FloorPathResult planFloorPath(const OccupancyGrid& grid,
                              const std::vector<mrpt::math::TPoint3D>& waypoints,
                              double clearance) {
  const GridGeometry& geom = grid.geometry();
  if (geom.empty()) throw std::invalid_argument("planFloorPath: empty grid");
  if (waypoints.size() < 2)
    throw std::invalid_argument("planFloorPath: needs at least 2 waypoints, got " +
                                std::to_string(waypoints.size()));
  if (!(clearance >= 0))
    throw std::invalid_argument("planFloorPath: clearance " + std::to_string(clearance) + " < 0");
  for (std::size_t w = 0; w < waypoints.size(); ++w)
    if (!std::isfinite(waypoints[w].x) || !std::isfinite(waypoints[w].y) ||
        !std::isfinite(waypoints[w].z))
      throw std::invalid_argument("planFloorPath: waypoint " + std::to_string(w) +
                                  " is not finite");

  FloorPathResult res;
  res.slice = geom.cellOf(waypoints.front()).at(2);
  if (res.slice < 0 || res.slice >= geom.nz) {
    res.status = FloorPathResult::Status::kBlockedWaypoint;
    res.message = "waypoint 0 " + pointText(waypoints.front()) + ": its height is outside the grid";
    return res;
  }
  const Slice s = makeSlice(grid, res.slice, clearance);
  std::vector<std::pair<int, int>> cells;
  for (std::size_t w = 0; w < waypoints.size(); ++w) {
    const auto c = s.cellOf(waypoints[w].x, waypoints[w].y);
    if (!s.passable.passableAt(c.first, c.second)) {
      res.status = FloorPathResult::Status::kBlockedWaypoint;
      res.message = "waypoint " + std::to_string(w) + " " + pointText(waypoints[w]) +
                    (s.inside(c.first, c.second)
                         ? " is occupied, unknown or closer than the clearance to an obstacle"
                         : " is outside the map");
      return res;
    }
    if (w == 0) {
      cells.push_back(c);
      continue;
    }
    GridPathOptions search;  // octile, no corner cutting, costs in metres
    search.step_cost = s.res;
    const auto leg = findGridPath(s.passable, cells.back(), c, search);
    if (leg.empty()) {
      res.status = FloorPathResult::Status::kNoPath;
      res.message = "no free floor path from waypoint " + std::to_string(w - 1) + " " +
                    pointText(waypoints[w - 1]) + " to waypoint " + std::to_string(w) + " " +
                    pointText(waypoints[w]);
      return res;
    }
    cells.insert(cells.end(), leg.begin() + 1, leg.end());
  }
  // Line-of-sight pruning: from each kept cell jump to the farthest cell still in free sight.
  std::vector<mrpt::math::TPoint3D> pts;
  for (const auto& c : cells) pts.push_back(s.centre(c.first, c.second));
  res.path.push_back(pts.front());
  for (std::size_t a = 0; a + 1 < pts.size();) {
    std::size_t b = a + 1;
    while (b + 1 < pts.size() && s.segmentPassable(pts[a], pts[b + 1])) ++b;
    res.path.push_back(pts[b]);
    a = b;
  }
  res.min_clearance = std::numeric_limits<double>::infinity();
  const double cap = clearance + 2.0;
  for (std::size_t i = 0; i + 1 < res.path.size(); ++i) {
    const auto& p = res.path[i];
    const auto& q = res.path[i + 1];
    const double len = std::hypot(q.x - p.x, q.y - p.y);
    res.length += len;
    const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * s.res))));
    for (int k = 0; k <= n; ++k) {
      const double u = static_cast<double>(k) / n;
      res.min_clearance = std::min(
          res.min_clearance, s.clearanceAt(p.x + u * (q.x - p.x), p.y + u * (q.y - p.y), cap));
    }
  }
  return res;
}

}  // namespace cinechaser
