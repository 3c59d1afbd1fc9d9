#pragma once
// Shortest 8-connected paths between two cells of a 2D grid of passable cells (A*), e.g. a
// horizontal slice of an OccupancyGrid with its obstacles grown by a clearance.
#include <cstdint>
#include <utility>
#include <vector>

namespace cinechaser {

/// Which cells of an nx × ny grid a path may enter; cell (i, j) is passable[i + nx * j].
struct PassabilityMask {
  int nx = 0;
  int ny = 0;
  std::vector<std::uint8_t> passable;  ///< 1 = passable, 0 = blocked; nx * ny values

  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny; }
  /// False outside the grid.
  bool passableAt(int i, int j) const {
    return inside(i, j) && passable[static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j];
  }
};

/// Options of findGridPath.
struct GridPathOptions {
  enum class Heuristic {
    kOctile,     ///< exact 8-connected distance to the goal
    kEuclidean,  ///< straight-line distance to the goal
  };
  Heuristic heuristic = Heuristic::kOctile;  ///< both are admissible; they break ties differently
  bool cut_corners = false;  ///< a diagonal step may pass between two blocked side cells
  double step_cost =
      1.0;  ///< cost of an axis step (a diagonal one costs sqrt(2) times it), e.g. the cell size
};

/// A* on the 8-connected passable cells of `mask` from `from` to `to` (cells (i, j)): a path
/// of least cost, both ends included; empty when `to` is unreachable. Ties between paths of
/// equal cost are broken deterministically. Throws std::invalid_argument when `from` or `to`
/// lies outside the grid, the mask has not nx * ny values, or step_cost is not > 0.
std::vector<std::pair<int, int>> findGridPath(const PassabilityMask& mask, std::pair<int, int> from,
                                              std::pair<int, int> to,
                                              const GridPathOptions& options = {});

}  // namespace cinechaser
