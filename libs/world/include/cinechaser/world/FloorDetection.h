#pragma once
// The floor or ground a target moves on, found in an occupancy grid so that the visibility field
// can leave it out (REFERENCE: "the floor is part of the map").
#include <cinechaser/world/OccupancyGrid.h>

#include <string>
#include <vector>

namespace cinechaser {

/// Where detectFloor found a floor: per (i, j) column, the layer above its floor run.
struct FloorDetection {
  bool found = false;                ///< enough columns have a floor run (kMinFloorShare)
  std::vector<int> top;              ///< per column i + nx*j: first layer above the floor, 0: none
  std::size_t floor_columns = 0;     ///< columns whose lowest occupied run is floor
  std::size_t occupied_columns = 0;  ///< columns with any occupied voxel
  double min_top_z = 0, max_top_z = 0;  ///< [m] lowest / highest floor top (found only)

  /// One line, e.g. "floor found in 87 % of the occupied columns, top at z = 0.00..0.40 m".
  std::string description() const;
};

/// Share of the occupied columns that must have a floor run for a floor to be found.
inline constexpr double kMinFloorShare = 0.2;

/// In each (x, y) column, the lowest run of occupied voxels is floor when it is at most
/// `max_thickness` [m] thick (thicker: a wall or building standing on it; a floor under it stays).
/// Floors 1..n voxels thick, with free space below, and stepped ground are found column by column;
/// a map with fewer than kMinFloorShare of its occupied columns so covered has no floor.
FloorDetection detectFloor(const OccupancyGrid& grid, double max_thickness);

/// Frees every voxel of a found floor and below it, column by column; returns the voxels freed.
std::size_t removeFloor(OccupancyGrid& grid, const FloorDetection& floor);

}  // namespace cinechaser
