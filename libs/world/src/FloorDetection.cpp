#include <cinechaser/io/TextFormat.h>
#include <cinechaser/world/FloorDetection.h>

#include <algorithm>
#include <limits>

namespace cinechaser {

std::string FloorDetection::description() const {
  if (!found)
    return "no floor found (" + std::to_string(floor_columns) + " of " +
           std::to_string(occupied_columns) + " occupied columns have a thin lowest layer)";
  const double share = occupied_columns ? 100.0 * floor_columns / occupied_columns : 0;
  return "floor found in " + textformat::formatFixed(share, 0) +
         " % of the occupied columns, top at z = " + textformat::formatFixed(min_top_z, 2) + ".." +
         textformat::formatFixed(max_top_z, 2) + " m";
}

FloorDetection detectFloor(const OccupancyGrid& grid, double max_thickness) {
  const GridGeometry& g = grid.geometry();
  FloorDetection f;
  f.top.assign(static_cast<std::size_t>(g.nx) * g.ny, 0);
  // Half a voxel of slack: a run of n voxels is n * resolution thick.
  const int max_cells = static_cast<int>(max_thickness / g.resolution + 0.5);
  int lo = std::numeric_limits<int>::max(), hi = -1;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      int k0 = 0;
      while (k0 < g.nz && !grid.occupied(i, j, k0)) ++k0;
      if (k0 == g.nz) continue;
      ++f.occupied_columns;
      int k1 = k0;
      while (k1 < g.nz && grid.occupied(i, j, k1)) ++k1;
      if (k1 - k0 > max_cells || k1 == g.nz) continue;
      ++f.floor_columns;
      f.top[i + static_cast<std::size_t>(g.nx) * j] = k1;
      lo = std::min(lo, k1);
      hi = std::max(hi, k1);
    }
  }
  f.found = f.floor_columns > 0 && f.floor_columns >= kMinFloorShare * f.occupied_columns;
  if (!f.found) {
    std::fill(f.top.begin(), f.top.end(), 0);
    return f;
  }
  f.min_top_z = g.min.z + lo * g.resolution;
  f.max_top_z = g.min.z + hi * g.resolution;
  return f;
}

std::size_t removeFloor(OccupancyGrid& grid, const FloorDetection& floor) {
  if (!floor.found) return 0;
  const GridGeometry& g = grid.geometry();
  if (floor.top.size() != static_cast<std::size_t>(g.nx) * g.ny)
    throw std::invalid_argument("removeFloor: detection of " + std::to_string(floor.top.size()) +
                                " columns for a grid of " + std::to_string(g.nx * g.ny));
  std::size_t freed = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      for (int k = 0; k < floor.top[i + static_cast<std::size_t>(g.nx) * j]; ++k)
        if (grid.cell(i, j, k) != OccupancyGrid::kFree) {
          grid.setCell(i, j, k, OccupancyGrid::kFree);
          ++freed;
        }
  return freed;
}

}  // namespace cinechaser
