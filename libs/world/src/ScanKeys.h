#pragma once
// The voxels one depth scan updates in an OctoMap, found as
// OccupancyOcTreeBase::computeUpdate finds them (its ray keys, its range rule, occupied ends
// winning over free ones), deduplicated on a grid instead of in hash sets.
#include <cinechaser/world/GridGeometry.h>
#include <octomap/OcTree.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cinechaser {
namespace online_detail {

/// The grid cells and the OctoMap keys of one tree: key = cell index + a per-axis offset.
class KeyGrid {
 public:
  /// `geometry.min` must be a multiple of the tree's resolution (one voxel per cell).
  KeyGrid(const GridGeometry& geometry, const octomap::OcTree& tree);
  /// The cell's linear index, false for a key outside the grid.
  bool index(const octomap::OcTreeKey& key, std::size_t& idx) const {
    const int i = static_cast<int>(key[0]) - off_[0], j = static_cast<int>(key[1]) - off_[1],
              k = static_cast<int>(key[2]) - off_[2];
    if (!g_.validCell(i, j, k)) return false;
    idx = g_.index(i, j, k);
    return true;
  }
  octomap::OcTreeKey key(std::size_t idx) const;
  const GridGeometry& geometry() const { return g_; }

 private:
  GridGeometry g_;
  int off_[3] = {0, 0, 0};
};

/// The free and occupied voxels of one scan: the voxels every ray crosses before its end are
/// free, the end's voxel occupied when the end lies within `max_range` of the origin (else the
/// ray is cut at max_range and clears only); a voxel both free and occupied is occupied. Equal,
/// as sets, to computeUpdate's free_cells and occupied_cells.
class ScanKeys {
 public:
  explicit ScanKeys(const KeyGrid& grid);

  void collect(const octomap::OcTree& tree, const octomap::Pointcloud& cloud,
               const octomap::point3d& origin, double max_range);

  /// The grid cells of the last scan, each once.
  const std::vector<std::size_t>& cells() const { return cells_; }
  bool occupied(std::size_t idx) const { return mark_[idx] & kOccupied; }
  /// The voxels outside the grid, each once, the two sets disjoint.
  const std::vector<octomap::OcTreeKey>& outsideFree() const { return out_free_; }
  const std::vector<octomap::OcTreeKey>& outsideOccupied() const { return out_occupied_; }

 private:
  static constexpr std::uint8_t kFree = 1, kOccupied = 2;
  void add(const octomap::OcTreeKey& key, std::uint8_t what);

  const KeyGrid& grid_;
  std::vector<std::uint8_t> mark_;  ///< per cell: kFree | kOccupied seen in this scan
  std::vector<std::size_t> cells_;
  std::vector<octomap::OcTreeKey> out_free_, out_occupied_;
  std::vector<std::uint64_t> packed_free_, packed_occupied_;  ///< sorting buffers
  octomap::KeyRay ray_;
};

}  // namespace online_detail
}  // namespace cinechaser
