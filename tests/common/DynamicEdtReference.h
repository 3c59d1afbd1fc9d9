#pragma once
// OctoMap's DynamicEDT3D run on the cells of an OccupancyGrid: the reference the ESDF test
// and benchmark compare against. Distances in metres, unsigned (0 inside obstacles).
#include <cinechaser/world/OccupancyGrid.h>
#include <dynamicEDT3D/dynamicEDT3D.h>

#include <cmath>
#include <memory>
#include <vector>

namespace cinechaser {

/// bool[x][y][z] occupancy as DynamicEDT3D::initializeMap wants it (it takes ownership).
inline bool*** dynamicEdtInput(const OccupancyGrid& grid) {
  const auto& g = grid.geometry();
  bool*** map = new bool**[g.nx];
  for (int i = 0; i < g.nx; ++i) {
    map[i] = new bool*[g.ny];
    for (int j = 0; j < g.ny; ++j) {
      map[i][j] = new bool[g.nz];
      for (int k = 0; k < g.nz; ++k) map[i][j][k] = grid.occupied(i, j, k);
    }
  }
  return map;
}

/// Builds DynamicEDT3D capped at `max_distance` [m] from a prepared input (consumed).
inline std::unique_ptr<DynamicEDT3D> runDynamicEdt(const GridGeometry& g, bool*** input,
                                                   double max_distance) {
  const double cells = max_distance / g.resolution;
  auto edt = std::make_unique<DynamicEDT3D>(static_cast<int>(std::ceil(cells * cells)));
  edt->initializeMap(g.nx, g.ny, g.nz, input);
  edt->update(true);
  return edt;
}

/// Its distances [m] in our cell order.
inline std::vector<float> dynamicEdtDistances(const OccupancyGrid& grid, double max_distance) {
  const auto& g = grid.geometry();
  const auto edt = runDynamicEdt(g, dynamicEdtInput(grid), max_distance);
  std::vector<float> out(g.size());
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        out[g.index(i, j, k)] = static_cast<float>(edt->getDistance(i, j, k) * g.resolution);
  return out;
}

}  // namespace cinechaser
