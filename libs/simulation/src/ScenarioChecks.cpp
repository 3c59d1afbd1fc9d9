#include <cinechaser/io/TextFormat.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/ScenarioChecks.h>
#include <cinechaser/world/FloorDetection.h>
#include <cinechaser/world/RasterOptions.h>

#include <cmath>

namespace cinechaser {
namespace {

std::string pct(double share) { return textformat::formatFixed(100 * share, 0) + " %"; }
std::string num(double v, int digits = 2) { return textformat::formatFixed(v, digits); }
std::string point(const mrpt::math::TPoint3D& p) {
  return "(" + num(p.x) + ", " + num(p.y) + ", " + num(p.z) + ")";
}

// Horizontally: a target above or below a map's heights (a 2D map's slab) is still on the map.
bool insideXY(const mrpt::math::TBoundingBox& b, const mrpt::math::TPoint3D& p) {
  return p.x >= b.min.x && p.y >= b.min.y && p.x <= b.max.x && p.y <= b.max.y;
}

}  // namespace

TargetPathReport classifyTargetPath(const Scenario& sc, const CheckRules& rules) {
  TargetPathReport r;
  const OccupancyGrid& grid = sc.collision_grid;
  const GridGeometry& g = grid.geometry();
  if (g.empty() || sc.target.size() == 0) return r;
  const FloorDetection floor = detectFloor(grid, RasterOptions().floor_max_thickness);
  const double t0 = sc.target.startTime(), t1 = sc.target.endTime();
  const std::size_t n =
      1 + static_cast<std::size_t>(std::max(0.0, std::floor((t1 - t0) / rules.sample_dt)));
  std::size_t occupied = 0, unknown = 0, outside = 0, below = 0, off_heights = 0;
  for (std::size_t s = 0; s < n; ++s) {
    const double t = std::min(t1, t0 + s * rules.sample_dt);
    const mrpt::math::TPoint3D p = sc.target.position(t);
    const mrpt::math::TPoint3D q{p.x, p.y, p.z + g.resolution};
    if (floor.found) {
      const auto c = g.cellOf(q);
      if (c[0] >= 0 && c[1] >= 0 && c[0] < g.nx && c[1] < g.ny) {
        const int top =
            floor.top[static_cast<std::size_t>(c[0]) + static_cast<std::size_t>(g.nx) * c[1]];
        const double top_z = g.min.z + top * g.resolution;
        if (top > 0 && p.z < top_z - g.resolution) {
          if (below++ == 0) {
            r.first_below_t = t - t0;
            r.first_below = p;
            r.floor_top_z = top_z;
          }
        }
      }
    }
    if (!insideXY(sc.map_bounds, q)) {
      if (outside++ == 0) r.first_outside_t = t - t0;
      continue;
    }
    // Above or below the map's heights the map says nothing (kThinMapShare warns of a slab).
    if (q.z < sc.map_bounds.min.z || q.z > sc.map_bounds.max.z) {
      ++off_heights;
      continue;
    }
    const auto cell = grid.cellAt(q);
    if (cell == OccupancyGrid::kOccupied) {
      if (occupied++ == 0) r.first_occupied_t = t - t0;
    } else if (cell == OccupancyGrid::kUnknown) {
      ++unknown;
    }
  }
  r.samples = n;
  r.occupied = static_cast<double>(occupied) / n;
  r.unknown = static_cast<double>(unknown) / n;
  r.outside = static_cast<double>(outside) / n;
  r.below_floor = static_cast<double>(below) / n;
  r.off_heights = static_cast<double>(off_heights) / n;
  return r;
}

std::vector<std::string> checkBeforeRun(const Scenario& sc, const HarnessOptions& harness,
                                        const CheckKeys& keys, const CheckRules& rules) {
  std::vector<std::string> warnings;
  // The chaser's start.
  const mrpt::math::TPoint3D start = chaserStart(sc, harness);
  const double phi = sc.collision->distance(start);
  if (phi <= 0) {
    const bool given = harness.chaser_start != "behind";
    throw ConfigError(
        "[" + keys.run_section + "] chaser_start = " + harness.chaser_start +
        ": the chaser's start " + point(start) + " is inside an obstacle (phi = " + num(phi) +
        " m); " +
        (given ? "give a free point"
               : "no free spot was found around the target at start_distance; give a free point "
                 "as chaser_start = x y z, or change start_distance or start_elevation"));
  }
  // The target's path against the map.
  const TargetPathReport r = classifyTargetPath(sc, rules);
  if (r.samples == 0) return warnings;
  const std::string bounds = point(sc.map_bounds.min) + " .. " + point(sc.map_bounds.max);
  const std::string below_what = "the target is below the floor for " + pct(r.below_floor) +
                                 " of its path (first at t = " + num(r.first_below_t, 1) +
                                 " s: z = " + num(r.first_below.z) +
                                 " m under a floor top at z = " + num(r.floor_top_z) + " m)";
  if (r.below_floor > rules.error_share)
    throw ConfigError(below_what + ": its heights are not the map's; raise the target with " +
                      keys.target_keys);
  const double off = r.occupied + r.unknown + r.outside;
  if (off > rules.error_share)
    throw ConfigError(
        "the target's frame disagrees with the map: " + pct(off) +
        " of its path lies in occupied (" + pct(r.occupied) + "), unknown (" + pct(r.unknown) +
        ") or outside the map's bounds " + bounds + " (" + pct(r.outside) +
        "); likely cause: the target's positions are in another frame than the map's (a rawlog's "
        "odometry frame need not be the map's); change " +
        keys.frame_keys);
  if (r.below_floor > rules.warn_share)
    warnings.push_back(below_what + "; check " + keys.target_keys);
  if (r.occupied > rules.warn_share)
    warnings.push_back("the target's path lies inside obstacles for " + pct(r.occupied) +
                       " of its path (first at t = " + num(r.first_occupied_t, 1) + " s); check " +
                       keys.target_keys);
  if (r.outside > rules.warn_share)
    warnings.push_back("the target's path lies outside the map's bounds " + bounds + " for " +
                       pct(r.outside) + " of its path (first at t = " + num(r.first_outside_t, 1) +
                       " s); the map may not cover it; check " + keys.target_keys);
  return warnings;
}

}  // namespace cinechaser
