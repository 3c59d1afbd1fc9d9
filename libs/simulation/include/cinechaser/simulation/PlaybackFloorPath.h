#pragma once
// A ground target's route through a 3D map: the shortest 8-connected path on the free cells
// of the map's horizontal slice at the target's height, kept `clearance` away from occupied
// cells, then shortened by line-of-sight pruning (the route never crosses a blocked cell).
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/math/TPoint3D.h>

#include <string>
#include <vector>

namespace cinechaser {

struct FloorPathResult {
  enum class Status {
    kOk,
    kBlockedWaypoint,  ///< a waypoint is outside the slice, occupied, unknown or closer than
                       ///< clearance to an obstacle
    kNoPath,           ///< two consecutive waypoints are not connected in the free slice
  };
  Status status = Status::kOk;
  std::string message;  ///< what failed, with the waypoint index and coordinates
  std::vector<mrpt::math::TPoint3D>
      path;           ///< [m] polyline from the first to the last waypoint, z = the slice height
  double length = 0;  ///< [m]
  double min_clearance =
      0;          ///< [m] min 2D distance of the path's cells to an occupied cell of the slice
  int slice = 0;  ///< [-] grid layer used (the one holding waypoints.front().z)
};

const char* toString(FloorPathResult::Status s);

/// Plans through `waypoints` in order on the slice of `grid` holding waypoints.front().z (all
/// path points get that z). A cell is traversable when it is free (unknown counts as blocked)
/// and its centre is at least `clearance` [m] from the centre of every occupied or unknown
/// cell of the slice. Throws std::invalid_argument for an empty grid, fewer than two
/// waypoints, non-finite coordinates or a negative clearance.
FloorPathResult planFloorPath(const OccupancyGrid& grid,
                              const std::vector<mrpt::math::TPoint3D>& waypoints, double clearance);

}  // namespace cinechaser
