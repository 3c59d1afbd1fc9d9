#pragma once
// The planner's map while chasing in unknown space: an OctoMap fed with depth scans, and the
// collision and visibility fields kept equal to Esdf::compute of their grids, updated over the
// cells each scan changed (IncrementalEsdf).
#include <cinechaser/world/IncrementalEsdf.h>
#include <mrpt/math/TBoundingBox.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace octomap {
class OcTree;
}

namespace cinechaser {

/// One depth scan in the world frame.
struct RangeScan {
  mrpt::math::TPoint3D origin{0, 0, 0};       ///< [m] the sensor's position
  std::vector<mrpt::math::TPoint3D> hits;     ///< [m] ray ends that returned (obstacle surface)
  std::vector<mrpt::math::TPoint3D> no_hits;  ///< [m] points along the rays that returned
                                              ///< nothing (cleared up to the maximum range)
};

/// What one OnlineMap::insert changed, and what it took.
struct MapUpdateStats {
  std::size_t octomap_changes = 0;     ///< cells whose state (unknown, free, occupied) changed
  std::size_t collision_changes = 0;   ///< cells of the collision grid that changed state
  std::size_t visibility_changes = 0;  ///< cells of the visibility grid that changed state
  std::size_t obstacle_changes = 0;    ///< cells of the seen-obstacle grid that changed state
  /// Cells each field's update transformed (EsdfUpdateStats::recomputedCells).
  std::size_t collision_cells = 0, visibility_cells = 0, obstacle_cells = 0;
  double insert_ms = 0;  ///< [ms] OctoMap ray casting and update, the cells' new states
  double fields_ms = 0;  ///< [ms] the three incremental fields
  bool changed() const { return collision_changes + visibility_changes + obstacle_changes > 0; }
};

/// How the planner's map starts.
struct OnlineMapSetup {
  GridGeometry geometry;  ///< the grid of both fields (aligned with the OctoMap's voxels:
                          ///< geometry.min a multiple of the resolution)
  /// What is known before the flight, on `geometry` (kUnknown: not known); null: nothing.
  const OccupancyGrid* prior = nullptr;
  /// Cells the visibility field counts free whatever is seen there (the floor the visibility
  /// raster rules remove, 1 = ignored), indexed like geometry; empty: none.
  std::vector<std::uint8_t> visibility_ignored;
  mrpt::math::TPoint3D start{0, 0, 0};  ///< [m] the chaser's start
  double start_bubble = 1.0;            ///< [m] radius around start counted free while unseen
  double max_range = 8.0;               ///< [m] the sensor's range (ray casting stops there)
  EsdfOptions esdf;                     ///< options of the three fields, but for the two caps below
  /// [m] the collision field's cap inside obstacles (its EsdfOptions::max_inside_distance);
  /// 0: esdf's.
  double collision_inside_cap = 0.0;
  /// [m] the seen-obstacle field's cap outside obstacles (its EsdfOptions::max_distance); 0:
  /// esdf's.
  double obstacle_cap = 0.0;

  /// Sets the two caps to the least the chase's readers need (doc/mapping.md, "The fields'
  /// caps"): the collision field inside to 2 cells (every test reads phi >= a level >= 0, and
  /// a cell 2 cells deep or more has no free cell among its 26 neighbours), the seen-obstacle
  /// field outside to `obstacle_epsilon` + 4 cells (the forecast reads its values and
  /// gradient only below obstacle_epsilon, and probes one cell around) when below esdf's cap.
  void capToReaders(double obstacle_epsilon);

  EsdfOptions collisionOptions() const;
  EsdfOptions visibilityOptions() const { return esdf; }
  EsdfOptions obstacleOptions() const;
};

/// The online map. Each cell has a state: the OctoMap's (occupied or free, by its occupancy
/// probability) where a scan has reached it, else the prior's, else unknown. The fields count:
/// - collision: occupied and unknown cells as obstacles, except unknown cells within
///   start_bubble of the start;
/// - visibility: occupied and unknown cells as obstacles (a line of sight through unknown space
///   is not free), except the visibility_ignored cells;
/// - seen obstacles: occupied cells only (unknown cells free), for the target's forecast: the
///   target walks where it walks, whether the drone has seen that space or not.
/// The three fields equal Esdf::compute of their grids after every insert.
class OnlineMap {
 public:
  /// Throws std::invalid_argument for an empty or misaligned geometry, a prior or mask of
  /// another size, or a non-positive range.
  explicit OnlineMap(const OnlineMapSetup& setup);
  ~OnlineMap();
  OnlineMap(const OnlineMap&) = delete;
  OnlineMap& operator=(const OnlineMap&) = delete;

  /// Casts the scan's rays into the OctoMap (free along each ray, occupied at its hit, up to
  /// max_range) and updates both grids and fields over the cells that changed. Non-finite
  /// points are skipped. Throws std::invalid_argument for a non-finite origin.
  MapUpdateStats insert(const RangeScan& scan);

  const Esdf& collisionField() const { return collision_.field(); }
  const Esdf& visibilityField() const { return visibility_.field(); }
  const Esdf& obstacleField() const { return obstacles_.field(); }
  const OccupancyGrid& collisionGrid() const { return collision_.grid(); }
  const OccupancyGrid& visibilityGrid() const { return visibility_.grid(); }
  const OccupancyGrid& obstacleGrid() const { return obstacles_.grid(); }
  /// The cells' states (kFree, kOccupied, kUnknown) as the class comment defines them.
  const OccupancyGrid& knownGrid() const { return known_; }
  /// [-] share of the cells whose centre lies in `box` that are no longer unknown (0 for a box
  /// holding no cell centre).
  double knownFraction(const mrpt::math::TBoundingBox& box) const;
  /// Voxels of the OctoMap (leaves, after pruning).
  std::size_t octomapLeaves() const;
  /// The OctoMap: after each insert, node for node the tree OcTree::insertPointCloud builds
  /// from the same scans (occupied ends within max_range, free rays, pruned on the fly).
  const octomap::OcTree& octree() const;

  struct Tree;

 private:
  using CellState = OccupancyGrid::Cell (OnlineMap::*)(std::size_t, OccupancyGrid::Cell) const;
  OccupancyGrid::Cell collisionState(std::size_t idx, OccupancyGrid::Cell known) const;
  OccupancyGrid::Cell visibilityState(std::size_t idx, OccupancyGrid::Cell known) const;
  OccupancyGrid::Cell obstacleState(std::size_t idx, OccupancyGrid::Cell known) const;
  /// A field's grid: each cell's state from its known state (collisionState or visibilityState).
  OccupancyGrid fieldGrid(CellState state) const;

  OnlineMapSetup setup_;
  OccupancyGrid known_;
  std::vector<std::uint8_t> bubble_;  // 1: within start_bubble of the start
  std::unique_ptr<Tree> tree_;
  IncrementalEsdf collision_, visibility_, obstacles_;
};

}  // namespace cinechaser
