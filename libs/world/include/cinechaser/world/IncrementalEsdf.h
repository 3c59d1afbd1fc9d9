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
  std::size_t rows = 0;           ///< x-lines of pass 1 recomputed (over a window)
  std::size_t columns = 0;        ///< y-lines of pass 2 recomputed (over a window)
  std::size_t pillars = 0;        ///< z-lines of pass 3 recomputed (over a window)
  std::size_t row_cells = 0;      ///< cells of the windows pass 1 transformed
  std::size_t column_cells = 0;   ///< cells of the windows pass 2 transformed
  std::size_t pillar_cells = 0;   ///< cells of the windows pass 3 transformed
  std::size_t changed_cells = 0;  ///< cells whose distance changed
  /// Cells transformed by the three passes together.
  std::size_t recomputedCells() const { return row_cells + column_cells + pillar_cells; }
};

/// An Esdf that follows changes of its occupancy grid.
///
/// The separable transform of Esdf::compute is kept pass by pass: the squared distances after
/// pass 1 (x) and pass 2 (y), and the distances pass 3 (z) gives. Every pass drops squared
/// distances beyond the cap (options.max_distance, c = its length in cells): they give the cap
/// whatever their value, so a value within the cap comes from a site at most c cells away along
/// each line. Then a change of cells inside a box B changes pass-1 values only on the x-rows
/// through B, within c cells of the changed cells; update() recomputes each such row over that
/// window, from the cells within 2c, then the y-lines whose pass-1 input changed, over the window c
/// around the change, then likewise the z-lines. With B of size bx x by x bz the cells transformed
/// are at most 3 (bx + 4c)(by + 4c)(bz + 4c) and the distances that can change lie in B grown by c:
/// the cost is O(affected cells), not O(map) nor O(lines x line length) (with a cap longer than the
/// grid, a window is the whole line). The field stays exactly equal to Esdf::compute of the changed
/// grid (the same integer arithmetic and the same dropping).
///
/// With a smaller cap inside (EsdfOptions::max_inside_distance, ci cells) the windows are
/// taken per kind: an occupied cell's value comes from sites within ci, a free cell's from
/// sites within c, so around a change inside a solid block (unknown space carved by a scan)
/// a line is recomputed over about 4 ci cells plus c around the nearest free cells, not 4 c.
///
/// Memory: 8 B per cell on top of the Esdf (4 B) and the grid (1 B).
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
  std::vector<std::int32_t> row_, column_;  ///< after passes 1 and 2 (encoded)
};

}  // namespace cinechaser
