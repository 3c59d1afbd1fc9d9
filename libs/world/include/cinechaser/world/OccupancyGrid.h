#pragma once
#include <cinechaser/world/GridGeometry.h>

#include <cstdint>
#include <vector>

namespace cinechaser {

/// Dense voxel occupancy with three states. Built by the map loaders (WorldMap);
/// the ESDF treats only kOccupied cells as obstacles.
class OccupancyGrid {
 public:
  enum Cell : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

  OccupancyGrid() = default;
  /// All cells start as `init`.
  explicit OccupancyGrid(const GridGeometry& geometry, Cell init = kFree);

  const GridGeometry& geometry() const { return geom_; }
  Cell cell(int i, int j, int k) const { return static_cast<Cell>(cells_[geom_.index(i, j, k)]); }
  void setCell(int i, int j, int k, Cell c) { cells_[geom_.index(i, j, k)] = c; }
  Cell cellAtIndex(std::size_t idx) const { return static_cast<Cell>(cells_[idx]); }
  void setCellAtIndex(std::size_t idx, Cell c) { cells_[idx] = c; }
  bool occupied(int i, int j, int k) const { return cell(i, j, k) == kOccupied; }
  /// Occupancy at a point; points outside the grid are reported as `outside`.
  Cell cellAt(const mrpt::math::TPoint3D& p, Cell outside = kUnknown) const;
  std::size_t countOccupied() const;
  const std::vector<std::uint8_t>& data() const { return cells_; }

 private:
  GridGeometry geom_;
  std::vector<std::uint8_t> cells_;
};

}  // namespace cinechaser
