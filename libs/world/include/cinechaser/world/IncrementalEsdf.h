#pragma once
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/OccupancyGrid.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cinechaser {

/// New state of one cell, for IncrementalEsdf::update.
struct CellChange {
  int i = 0, j = 0, k = 0;
  OccupancyGrid::Cell cell = OccupancyGrid::kFree;
};

/// What one IncrementalEsdf::update recomputed.
struct EsdfUpdateStats {
  std::size_t flipped_cells = 0;  ///< cells that became or stopped being occupied
  std::size_t rows = 0;           ///< x-lines of pass 1 recomputed
  std::size_t columns = 0;        ///< y-lines of pass 2 recomputed
  std::size_t pillars = 0;        ///< z-lines of pass 3 recomputed
  std::size_t changed_cells = 0;  ///< cells whose distance changed
};

/// An Esdf that follows changes of its occupancy grid.
///
/// The separable transform of Esdf::compute is kept pass by pass: the squared distances after
/// pass 1 (x), pass 2 (y) and pass 3 (z). A change of cells inside the box B changes the
/// pass-1 values of the x-rows through B only; update() recomputes those rows, then only the
/// y-lines through the x-range where pass 1 changed, then only the z-lines over the (x, y)
/// range where pass 2 changed. The cost follows the region whose values change (times the
/// line length), not the map, and the field stays exactly equal to Esdf::compute of the
/// changed grid (the same integer arithmetic on the same lines).
///
/// Memory: 12 B per cell on top of the Esdf (4 B) and the grid (1 B).
class IncrementalEsdf {
 public:
  explicit IncrementalEsdf(OccupancyGrid grid, const EsdfOptions& options = {});

  const Esdf& field() const { return esdf_; }
  const OccupancyGrid& grid() const { return grid_; }

  /// Applies the changes (later entries win) and updates the field. Throws
  /// std::invalid_argument naming the entry for a cell outside the grid or an invalid state;
  /// then nothing is changed.
  EsdfUpdateStats update(const std::vector<CellChange>& changes);

 private:
  OccupancyGrid grid_;
  EsdfOptions opts_;
  Esdf esdf_;
  std::vector<std::int32_t> row_, column_, sq_;  ///< after passes 1, 2 and 3 (encoded)
};

}  // namespace cinechaser
