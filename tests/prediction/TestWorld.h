#pragma once
// Small synthetic worlds and observation sequences for the prediction tests and benchmark.
#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/OccupancyGrid.h>

#include <vector>

namespace cinechaser::test {

struct Box {
  mrpt::math::TPoint3D lo, hi;  ///< [m] occupied where a cell centre lies inside
};

/// A grid over [lo, hi] at `resolution` with the given boxes occupied, and its ESDF.
inline Esdf makeWorld(const mrpt::math::TPoint3D& lo, const mrpt::math::TPoint3D& hi,
                      double resolution, const std::vector<Box>& boxes) {
  const GridGeometry g = GridGeometry::covering(lo, hi, resolution);
  OccupancyGrid grid(g);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        for (const auto& b : boxes)
          if (c.x >= b.lo.x && c.x <= b.hi.x && c.y >= b.lo.y && c.y <= b.hi.y && c.z >= b.lo.z &&
              c.z <= b.hi.z)
            grid.setCell(i, j, k, OccupancyGrid::kOccupied);
      }
  return Esdf::compute(grid);
}

/// Observations start + velocity * t at t = 0, dt, ..., (n-1) dt after t0.
inline TimedPoints lineObservations(Timestamp t0, const mrpt::math::TPoint3D& start,
                                    const mrpt::math::TPoint3D& velocity, int n, double dt) {
  TimedPoints obs;
  for (int i = 0; i < n; ++i) obs.push_back({addSeconds(t0, i * dt), start + velocity * (i * dt)});
  return obs;
}

}  // namespace cinechaser::test
