#pragma once
// Small synthetic worlds for the preplanner and segment-clearance tests: occupied axis-aligned
// boxes on a voxel grid, a collision ESDF with the floor and a visibility ESDF without it.
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <Eigen/Core>

#include <random>
#include <vector>

namespace cinechaser {
namespace testing_worlds {

struct Block {
  Eigen::Vector3d lo, hi;  ///< [m] occupied where a cell centre lies inside
};

struct World {
  OccupancyGrid collision_grid, visibility_grid;
  Esdf collision, visibility;
};

inline void fill(OccupancyGrid& grid, const Block& b) {
  const GridGeometry& g = grid.geometry();
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        if (c.x >= b.lo.x() && c.x <= b.hi.x() && c.y >= b.lo.y() && c.y <= b.hi.y() &&
            c.z >= b.lo.z() && c.z <= b.hi.z())
          grid.setCell(i, j, k, OccupancyGrid::kOccupied);
      }
}

/// World over [lo, hi] at `res`; `floor`: the bottom cell layer is occupied in the collision grid.
inline World makeWorld(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double res,
                       const std::vector<Block>& blocks, bool floor = true) {
  World w;
  const GridGeometry g =
      GridGeometry::covering({lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()}, res);
  w.collision_grid = OccupancyGrid(g);
  w.visibility_grid = OccupancyGrid(g);
  for (const Block& b : blocks) {
    fill(w.collision_grid, b);
    fill(w.visibility_grid, b);
  }
  if (floor)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) w.collision_grid.setCell(i, j, 0, OccupancyGrid::kOccupied);
  EsdfOptions eo;
  eo.max_distance = 10.0;
  w.collision = Esdf::compute(w.collision_grid, eo);
  w.visibility = Esdf::compute(w.visibility_grid, eo);
  return w;
}

/// Random pillars and floating boxes that keep `keep_free` points (with radius) free.
inline std::vector<Block> randomBlocks(std::mt19937& rng, const Eigen::Vector3d& lo,
                                       const Eigen::Vector3d& hi, int count,
                                       const std::vector<Eigen::Vector3d>& keep_free,
                                       double free_radius) {
  std::uniform_real_distribution<double> ux(lo.x(), hi.x()), uy(lo.y(), hi.y()), uz(lo.z(), hi.z());
  std::uniform_real_distribution<double> size(0.3, 1.2), height(0.5, hi.z() - lo.z());
  std::vector<Block> out;
  while (static_cast<int>(out.size()) < count) {
    const Eigen::Vector3d c(ux(rng), uy(rng), uz(rng));
    const Eigen::Vector3d half(size(rng), size(rng), 0.5 * height(rng));
    Block b{c - half, c + half};
    bool ok = true;
    for (const auto& p : keep_free) {
      const Eigen::Vector3d q = p.cwiseMax(b.lo).cwiseMin(b.hi);
      if ((q - p).norm() < free_radius) ok = false;
    }
    if (ok) out.push_back(b);
  }
  return out;
}

}  // namespace testing_worlds
}  // namespace cinechaser
