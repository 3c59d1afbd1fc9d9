#include "RandomChase.h"

#include <cinechaser/simulation/Simulator.h>
#include <cinechaser/world/GridPath.h>
#include <cinechaser/world/PrimitiveWorld.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

namespace cinechaser {
namespace {

constexpr double kCell = 0.2;            // [m] routing grid
constexpr double kOccCell = 0.1;         // [m] footprint sampling for the clearance
constexpr double kRouteClearance = 0.5;  // [m] the target path keeps this from solids
constexpr double kViaClearance = 0.8;    // [m] via-points keep this
constexpr double kBorderMargin = 1.5;    // [m] the route keeps this from the world's edge
constexpr double kGapInflation = 0.55;   // [m] solids' boxes, grown by this, do not overlap
constexpr int kMaxAttempts = 50;

/// 2D clearance of the ground level (at the target's height) on a kCell grid.
struct ClearanceGrid {
  double h = 0;
  int n = 0;
  std::vector<double> c;
  double covered = 0;  // [-] part of the ground (at z) inside solids
  double at(int i, int j) const {
    return (i < 0 || j < 0 || i >= n || j >= n) ? -1.0 : c[j * n + i];
  }
  double atPoint(double x, double y) const {
    return at(static_cast<int>(std::floor((x + h) / kCell)),
              static_cast<int>(std::floor((y + h) / kCell)));
  }
  mrpt::math::TPoint3D center(int i, int j, double z) const {
    return {-h + (i + 0.5) * kCell, -h + (j + 0.5) * kCell, z};
  }
};

ClearanceGrid clearanceGrid(const PrimitiveWorld& w, double h, double z) {
  const int m = static_cast<int>(std::round(2 * h / kOccCell));
  std::vector<char> occ(static_cast<std::size_t>(m) * m);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i)
      occ[j * m + i] = w.occupied({-h + (i + 0.5) * kOccCell, -h + (j + 0.5) * kOccCell, z});
  ClearanceGrid g;
  g.covered = static_cast<double>(std::count(occ.begin(), occ.end(), 1)) / occ.size();
  g.h = h;
  g.n = static_cast<int>(std::round(2 * h / kCell));
  g.c.assign(static_cast<std::size_t>(g.n) * g.n, 0.0);
  const int win = static_cast<int>(std::ceil(2.0 / kOccCell));
  for (int j = 0; j < g.n; ++j)
    for (int i = 0; i < g.n; ++i) {
      const auto p = g.center(i, j, z);
      double best =
          std::min({p.x + h, h - p.x, p.y + h, h - p.y}) - kBorderMargin + kRouteClearance;
      const int ci = static_cast<int>((p.x + h) / kOccCell),
                cj = static_cast<int>((p.y + h) / kOccCell);
      for (int b = std::max(0, cj - win); b < std::min(m, cj + win); ++b)
        for (int a = std::max(0, ci - win); a < std::min(m, ci + win); ++a)
          if (occ[b * m + a])
            best = std::min(
                best, std::hypot(-h + (a + 0.5) * kOccCell - p.x, -h + (b + 0.5) * kOccCell - p.y) -
                          0.5 * kOccCell);
      g.c[j * g.n + i] = best;
    }
  return g;
}

/// The cells of the grid with clearance >= kRouteClearance.
PassabilityMask routeMask(const ClearanceGrid& g) {
  PassabilityMask mask{g.n, g.n, std::vector<std::uint8_t>(g.c.size())};
  for (std::size_t k = 0; k < g.c.size(); ++k) mask.passable[k] = g.c[k] >= kRouteClearance;
  return mask;
}

/// A shortest 8-connected route over the mask's cells (corners may be cut); empty if none.
std::vector<std::pair<int, int>> route(const PassabilityMask& mask, std::pair<int, int> s,
                                       std::pair<int, int> e) {
  GridPathOptions options;
  options.heuristic = GridPathOptions::Heuristic::kEuclidean;
  options.cut_corners = true;
  return findGridPath(mask, s, e, options);
}

bool segmentClear(const ClearanceGrid& g, const mrpt::math::TPoint3D& a,
                  const mrpt::math::TPoint3D& b) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.05)));
  for (int s = 0; s <= steps; ++s) {
    const double u = static_cast<double>(s) / steps;
    if (g.atPoint(a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)) < kRouteClearance) return false;
  }
  return true;
}

/// Greedy line-of-sight shortcut of a cell path (first and last points kept).
std::vector<mrpt::math::TPoint3D> shortcut(const ClearanceGrid& g,
                                           const std::vector<std::pair<int, int>>& cells,
                                           double z) {
  std::vector<mrpt::math::TPoint3D> pts;
  for (const auto& [i, j] : cells) pts.push_back(g.center(i, j, z));
  std::vector<mrpt::math::TPoint3D> out{pts.front()};
  std::size_t i = 0;
  while (i + 1 < pts.size()) {
    std::size_t j = pts.size() - 1;
    while (j > i + 1 && !segmentClear(g, pts[i], pts[j])) --j;
    out.push_back(pts[j]);
    i = j;
  }
  return out;
}

std::string pointList(const std::vector<mrpt::math::TPoint3D>& pts) {
  std::ostringstream os;
  os.precision(10);
  for (std::size_t i = 0; i < pts.size(); ++i)
    os << (i ? "; " : "") << pts[i].x << " " << pts[i].y << " " << pts[i].z;
  return os.str();
}

struct World {
  std::string ini;
  int obstacles = 0;
};

/// Random solids: boxes, cylinders, L-shapes (ground based) and raised slabs the target can
/// pass under; ground-based solids keep gaps of at least 2 kGapInflation between their boxes.
World randomWorld(std::mt19937& rng, const RandomChaseSpec& spec) {
  const double h = spec.half_extent;
  std::uniform_real_distribution<double> U(0.0, 1.0);
  auto uni = [&](double a, double b) { return a + (b - a) * U(rng); };
  std::ostringstream os;
  os.precision(6);
  os << "# random dense world (cinechaser_stress)\n[bounds]\nmin = " << -h << " " << -h
     << " -0.2\nmax = " << h << " " << h
     << " 7\n\n[ground]\ntype = ground\nz = 0\nthickness = 0.2\nmin = " << -h << " " << -h
     << "\nmax = " << h << " " << h << "\n\n";
  std::vector<mrpt::math::TBoundingBox> placed;
  const int wanted =
      spec.min_obstacles + static_cast<int>(U(rng) * (spec.max_obstacles - spec.min_obstacles + 1));
  int count = 0;
  for (int tries = 0; tries < 5000 && count < wanted; ++tries) {
    // Most solids are axis-aligned (their box is their footprint), some are turned.
    const double r = U(rng), cx = uni(-h + 1, h - 1), cy = uni(-h + 1, h - 1);
    const bool turned = U(rng) < 0.3;
    const double yaw = turned ? uni(0, 180) : 90.0 * static_cast<int>(U(rng) * 2);
    std::ostringstream sec;
    sec.precision(6);
    double ex = 0, ey = 0;  // half extents of the footprint's bounding box
    bool raised = false;
    sec << "[o" << count << "]\n";
    if (r < 0.5) {
      const double sx = uni(1.0, 4.5), sy = uni(1.0, 4.5);
      ex = turned ? 0.5 * std::hypot(sx, sy) : 0.5 * (yaw > 45 ? sy : sx);
      ey = turned ? 0.5 * std::hypot(sx, sy) : 0.5 * (yaw > 45 ? sx : sy);
      sec << "type = box\ncenter = " << cx << " " << cy << "\nsize = " << sx << " " << sy
          << "\nheight = " << uni(1.5, 6.0) << "\nyaw_deg = " << yaw << "\n";
    } else if (r < 0.7) {
      const double rad = uni(0.3, 1.2);
      ex = ey = rad;
      sec << "type = cylinder\ncenter = " << cx << " " << cy << "\nradius = " << rad
          << "\nheight = " << uni(1.5, 6.0) << "\n";
    } else if (r < 0.88) {
      const double sx = uni(2.5, 4.5), sy = uni(2.5, 4.5);
      ex = turned ? 0.5 * std::hypot(sx, sy) : 0.5 * (yaw > 45 ? sy : sx);
      ey = turned ? 0.5 * std::hypot(sx, sy) : 0.5 * (yaw > 45 ? sx : sy);
      sec << "type = L\ncenter = " << cx << " " << cy << "\nsize = " << sx << " " << sy
          << "\nthickness = " << uni(0.8, 1.2) << "\nheight = " << uni(1.5, 5.0)
          << "\nyaw_deg = " << yaw << "\n";
    } else {
      const double sx = uni(0.8, 1.6), sy = uni(3.0, 6.0), base = uni(2.2, 3.5);
      ex = ey = 0.5 * std::hypot(sx, sy);
      raised = true;
      sec << "type = box\ncenter = " << cx << " " << cy << "\nsize = " << sx << " " << sy
          << "\nbase_z = " << base << "\nheight = " << uni(0.4, 0.8) << "\nyaw_deg = " << yaw
          << "\n";
    }
    if (!raised) {
      const mrpt::math::TBoundingBox bb({cx - ex - kGapInflation, cy - ey - kGapInflation, 0},
                                        {cx + ex + kGapInflation, cy + ey + kGapInflation, 1});
      bool overlap = false;
      for (const auto& o : placed)
        overlap |=
            bb.min.x < o.max.x && o.min.x < bb.max.x && bb.min.y < o.max.y && o.min.y < bb.max.y;
      if (overlap) continue;
      placed.push_back(bb);
    }
    os << sec.str() << "\n";
    ++count;
  }
  return {os.str(), count};
}

}  // namespace

RandomChase generateRandomChase(unsigned seed, const RandomChaseSpec& spec, const std::string& dir,
                                const std::string& planner_ini) {
  std::mt19937 rng(seed * 2654435761u + 12345u);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const double z = spec.target_height;
  for (int attempt = 1; attempt <= kMaxAttempts; ++attempt) {
    RandomChase rc;
    rc.attempts = attempt;
    const World world = randomWorld(rng, spec);
    rc.world_ini = dir + "/world_" + std::to_string(seed) + ".ini";
    std::ofstream(rc.world_ini) << world.ini;
    const PrimitiveWorld pw = PrimitiveWorld::loadFromFile(rc.world_ini);
    rc.obstacles = world.obstacles;
    const ClearanceGrid g = clearanceGrid(pw, spec.half_extent, z);
    rc.footprint_fraction = g.covered;
    const PassabilityMask mask = routeMask(g);
    std::vector<std::pair<int, int>> free_cells;
    for (int j = 0; j < g.n; ++j)
      for (int i = 0; i < g.n; ++i)
        if (g.at(i, j) >= kViaClearance) free_cells.push_back({i, j});
    if (free_cells.size() < 10) continue;
    auto pick = [&] {
      return free_cells[static_cast<std::size_t>(U(rng) * free_cells.size()) % free_cells.size()];
    };
    // Start and via-points, consecutive ones at least min_leg apart and connected.
    std::vector<std::pair<int, int>> stops{pick()};
    std::vector<std::vector<mrpt::math::TPoint3D>> legs;
    bool ok = true;
    for (int v = 0; v < spec.via_points && ok; ++v) {
      ok = false;
      for (int t = 0; t < 60 && !ok; ++t) {
        const auto c = pick();
        const auto a = g.center(stops.back().first, stops.back().second, z),
                   b = g.center(c.first, c.second, z);
        if (a.distanceTo(b) < spec.min_leg) continue;
        const auto cells = route(mask, stops.back(), c);
        if (cells.size() < 2) continue;
        legs.push_back(shortcut(g, cells, z));
        stops.push_back(c);
        ok = true;
      }
    }
    if (!ok) continue;
    if (spec.loops > 1) {  // close the loop back to the start
      const auto cells = route(mask, stops.back(), stops.front());
      if (cells.size() < 2) continue;
      legs.push_back(shortcut(g, cells, z));
    }
    std::vector<mrpt::math::TPoint3D> waypoints{legs.front().front()}, via;
    for (int l = 0; l < spec.loops; ++l)
      for (const auto& leg : legs) {
        waypoints.insert(waypoints.end(), leg.begin() + 1, leg.end());
        via.push_back(leg.back());
      }
    for (std::size_t i = 1; i < waypoints.size(); ++i)
      rc.route_length += waypoints[i].distanceTo(waypoints[i - 1]);
    // Covers over the route (raised slabs the target walks under, hidden from above): they
    // force the chaser down to a low line of sight or into an occlusion.
    {
      std::ofstream f(rc.world_ini, std::ios::app);
      for (int c = 0; c < spec.route_covers && waypoints.size() >= 2; ++c) {
        const std::size_t i =
            1 + static_cast<std::size_t>(U(rng) * (waypoints.size() - 1)) % (waypoints.size() - 1);
        const double u = U(rng);
        const auto& a = waypoints[i - 1];
        const auto& b = waypoints[i];
        const double yaw = std::atan2(b.y - a.y, b.x - a.x) * 180 / M_PI;
        f << "[cover" << c << "]\ntype = box\ncenter = " << a.x + u * (b.x - a.x) << " "
          << a.y + u * (b.y - a.y) << "\nsize = " << 2.0 + 2.0 * U(rng) << " " << 1.6 + 0.8 * U(rng)
          << "\nbase_z = " << 1.8 + 0.8 * U(rng) << "\nheight = 0.4\nyaw_deg = " << yaw << "\n\n";
      }
    }
    const double speed = spec.min_speed + (spec.max_speed - spec.min_speed) * U(rng);
    rc.scenario_ini = dir + "/chase_" + std::to_string(seed) + ".ini";
    {
      std::ofstream f(rc.scenario_ini);
      f << "# random chase " << seed << " (cinechaser_stress); world " << rc.world_ini
        << "\n[include]\nfiles = " << planner_ini << "\n\n[scenario]\nname = random_" << seed
        << "\n\n[world]\nsource = primitives\npath = world_" << seed
        << ".ini\n\n[world.collision]\nresolution = 0.1\n\n[world.visibility]\nresolution = 0.1\n"
        << "\n[target]\ntype = scripted\nwaypoints = " << pointList(waypoints)
        << "\nvia_points = " << pointList(via) << "\nspeed = " << speed
        << "\n\n[simulation]\ndt = 0.05\ntail = 1\nobservation_rate = 10\nseed = " << seed << "\n";
    }
    rc.scenario = loadScenario(rc.scenario_ini);
    if (rc.scenario.collision->distance(chaserStart(rc.scenario)) <
        rc.scenario.chase.preplanner.r_safe)
      continue;
    return rc;
  }
  throw std::runtime_error("random chase " + std::to_string(seed) + ": no usable world in " +
                           std::to_string(kMaxAttempts) + " attempts");
}

}  // namespace cinechaser
