#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/world/OnlineMap.h>
#include <mrpt/system/CTicTac.h>
#include <octomap/OcTree.h>

#include "ScanKeys.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

namespace {

/// One voxel update of a batch: its key's Morton code (the child index of every level, the
/// root's first), the grid cell it belongs to (or none), and whether it is a hit.
struct VoxelUpdate {
  std::uint64_t code;
  std::size_t idx;
  bool occupied;
};

/// The bits of v at every third bit of the result (bit b at bit 3b).
std::uint64_t spreadBits3(std::uint64_t v) {
  v &= 0xffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

/// The Morton code of an OctoMap key in the order of computeChildIdx (x the lowest bit of a
/// level's child index, z the highest): sorting by it sorts the keys depth first, children in
/// index order.
std::uint64_t mortonCode(const octomap::OcTreeKey& key) {
  return spreadBits3(key[0]) | spreadBits3(key[1]) << 1 | spreadBits3(key[2]) << 2;
}

/// An OcTree that applies a batch of voxel updates in one walk: each node on the updates' paths
/// is descended into once and has its children pruned or its occupancy set from them once, after
/// its last update, instead of once per update. The tree is node for node the one updateNode(key,
/// occupied) per voxel gives: a node's pruning and value depend only on its children after its
/// last update, and pruning then re-expanding a node restores the same children.
class ScanOcTree : public octomap::OcTree {
 public:
  using octomap::OcTree::OcTree;
  /// updateNode(key, occupied) for every update of `batch` (sorted by code, each voxel once,
  /// none at the clamping bound the update moves towards, so updateNode would not return
  /// early); done(update, leaf) is called with the voxel's node right after its update.
  template <typename Done>
  void updateBatch(const std::vector<VoxelUpdate>& batch, Done done) {
    if (batch.empty()) return;
    bool created_root = false;
    if (root == nullptr) {
      root = new octomap::OcTreeNode();
      ++tree_size;
      created_root = true;
    }
    updateRecurs(root, created_root, batch.data(), batch.data() + batch.size(), 0, done);
  }

 private:
  /// updateNodeRecurs (not lazy) for the updates [b, e), all below `node` at `depth`.
  template <typename Done>
  void updateRecurs(octomap::OcTreeNode* node, bool node_just_created, const VoxelUpdate* b,
                    const VoxelUpdate* e, unsigned depth, Done& done) {
    if (depth == tree_depth) {  // one voxel (the batch holds each voxel once)
      updateNodeLogOdds(node, b->occupied ? prob_hit_log : prob_miss_log);
      done(*b, node);
      return;
    }
    const unsigned shift = 3 * (tree_depth - 1 - depth);
    while (b != e) {
      const unsigned pos = static_cast<unsigned>(b->code >> shift) & 7u;
      const VoxelUpdate* m = b + 1;
      while (m != e && (static_cast<unsigned>(m->code >> shift) & 7u) == pos) ++m;
      bool created = false;
      if (!nodeChildExists(node, pos)) {
        if (!nodeHasChildren(node) && !node_just_created) {
          expandNode(node);  // a pruned node
        } else {
          createNodeChild(node, pos);
          created = true;
        }
      }
      updateRecurs(getNodeChild(node, pos), created, b, m, depth + 1, done);
      b = m;
    }
    if (!pruneNode(node)) node->updateOccupancyChildren();
  }
};

}  // namespace

struct OnlineMap::Tree {
  explicit Tree(const GridGeometry& g)
      : octree(g.resolution), grid(g, octree), keys(grid), clamped(g.size(), kNotClamped) {}
  static constexpr std::uint8_t kNotClamped = 0, kClampedFree = 1, kClampedOccupied = 2;
  ScanOcTree octree;
  online_detail::KeyGrid grid;
  online_detail::ScanKeys keys;
  /// Per cell: its voxel's log-odds at the tree's lower or upper clamping bound, where an
  /// update in that direction changes nothing (OctoMap's updateNode returns early there).
  std::vector<std::uint8_t> clamped;
  std::vector<VoxelUpdate> batch;  ///< the updates of one scan, kept between scans
};

namespace {

using Cell = OccupancyGrid::Cell;

const OnlineMapSetup& checked(const OnlineMapSetup& s) {
  const GridGeometry& g = s.geometry;
  std::ostringstream os;
  os << "OnlineMap: ";
  if (g.empty() || !(g.resolution > 0)) {
    os << "empty grid (" << g.nx << "x" << g.ny << "x" << g.nz << ")";
    throw std::invalid_argument(os.str());
  }
  const double m[3] = {g.min.x, g.min.y, g.min.z};
  for (double v : m) {
    const double q = v / g.resolution;
    if (!std::isfinite(q) || std::abs(q - std::round(q)) > 1e-6) {
      os << "the grid's corner " << g.min.asString() << " is not a multiple of its resolution "
         << g.resolution << " (its cells would not align with the OctoMap's voxels)";
      throw std::invalid_argument(os.str());
    }
  }
  if (s.prior && s.prior->data().size() != g.size()) {
    os << "the prior grid has " << s.prior->data().size() << " cells, the map " << g.size();
    throw std::invalid_argument(os.str());
  }
  if (!s.visibility_ignored.empty() && s.visibility_ignored.size() != g.size()) {
    os << "visibility_ignored has " << s.visibility_ignored.size() << " cells, the map "
       << g.size();
    throw std::invalid_argument(os.str());
  }
  if (!(s.collision_inside_cap >= 0) || !(s.obstacle_cap >= 0)) {
    os << "collision_inside_cap = " << s.collision_inside_cap
       << " and obstacle_cap = " << s.obstacle_cap << " must be >= 0 (0: the esdf options')";
    throw std::invalid_argument(os.str());
  }
  if (!(s.max_range > 0) || !std::isfinite(s.max_range) || !(s.start_bubble >= 0)) {
    os << "max_range = " << s.max_range
       << " must be positive and finite, start_bubble = " << s.start_bubble << " >= 0";
    throw std::invalid_argument(os.str());
  }
  return s;
}

OccupancyGrid initialKnown(const OnlineMapSetup& s) {
  return s.prior ? *s.prior : OccupancyGrid(s.geometry, OccupancyGrid::kUnknown);
}

std::vector<std::uint8_t> bubbleMask(const OnlineMapSetup& s) {
  const GridGeometry& g = s.geometry;
  std::vector<std::uint8_t> mask(g.size(), 0);
  const double r2 = s.start_bubble * s.start_bubble;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        const double dx = c.x - s.start.x, dy = c.y - s.start.y, dz = c.z - s.start.z;
        if (dx * dx + dy * dy + dz * dz <= r2) mask[g.index(i, j, k)] = 1;
      }
  return mask;
}

}  // namespace

void OnlineMapSetup::capToReaders(double obstacle_epsilon) {
  constexpr double kCollisionInsideCells = 2, kObstacleMarginCells = 4;
  if (!(obstacle_epsilon >= 0) || !std::isfinite(obstacle_epsilon)) {
    std::ostringstream os;
    os << "OnlineMapSetup::capToReaders: obstacle_epsilon = " << obstacle_epsilon
       << " must be finite and >= 0";
    throw std::invalid_argument(os.str());
  }
  collision_inside_cap = std::min(esdf.insideCap(), kCollisionInsideCells * geometry.resolution);
  const double obstacle = obstacle_epsilon + kObstacleMarginCells * geometry.resolution;
  obstacle_cap = obstacle < esdf.max_distance ? obstacle : 0.0;
}

EsdfOptions OnlineMapSetup::collisionOptions() const {
  EsdfOptions o = esdf;
  if (collision_inside_cap > 0) o.max_inside_distance = collision_inside_cap;
  return o;
}

EsdfOptions OnlineMapSetup::obstacleOptions() const {
  EsdfOptions o = esdf;
  if (obstacle_cap > 0) {
    o.max_inside_distance = o.insideCap();  // the inside keeps esdf's cap
    o.max_distance = obstacle_cap;
  }
  return o;
}

OnlineMap::OnlineMap(const OnlineMapSetup& setup)
    : setup_(checked(setup)),
      known_(initialKnown(setup_)),
      bubble_(bubbleMask(setup_)),
      tree_(std::make_unique<Tree>(setup_.geometry)),
      collision_(fieldGrid(&OnlineMap::collisionState), setup_.collisionOptions()),
      visibility_(fieldGrid(&OnlineMap::visibilityState), setup_.visibilityOptions()),
      obstacles_(fieldGrid(&OnlineMap::obstacleState), setup_.obstacleOptions()) {
  setup_.prior = nullptr;  // not kept: known_ holds it
}

OnlineMap::~OnlineMap() = default;

OccupancyGrid OnlineMap::fieldGrid(CellState state) const {
  OccupancyGrid g(setup_.geometry);
  for (std::size_t n = 0; n < g.data().size(); ++n)
    g.setCellAtIndex(n, (this->*state)(n, known_.cellAtIndex(n)));
  return g;
}

Cell OnlineMap::collisionState(std::size_t idx, Cell known) const {
  if (known == OccupancyGrid::kFree) return OccupancyGrid::kFree;
  if (known == OccupancyGrid::kUnknown && bubble_[idx]) return OccupancyGrid::kFree;
  return OccupancyGrid::kOccupied;
}

Cell OnlineMap::visibilityState(std::size_t idx, Cell known) const {
  if (!setup_.visibility_ignored.empty() && setup_.visibility_ignored[idx])
    return OccupancyGrid::kFree;
  return known == OccupancyGrid::kFree ? OccupancyGrid::kFree : OccupancyGrid::kOccupied;
}

Cell OnlineMap::obstacleState(std::size_t idx, Cell known) const {
  (void)idx;
  return known == OccupancyGrid::kOccupied ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
}

MapUpdateStats OnlineMap::insert(const RangeScan& scan) {
  if (!isFinite(scan.origin))
    throw std::invalid_argument("OnlineMap::insert: non-finite sensor origin " +
                                scan.origin.asString());
  MapUpdateStats stats;
  mrpt::system::CTicTac tic;
  auto& tree = tree_->octree;
  const octomap::point3d origin(static_cast<float>(scan.origin.x),
                                static_cast<float>(scan.origin.y),
                                static_cast<float>(scan.origin.z));
  octomap::Pointcloud cloud;
  cloud.reserve(scan.hits.size() + scan.no_hits.size());
  const double range = setup_.max_range;
  for (const auto& p : scan.hits) {
    if (!isFinite(p)) continue;
    cloud.push_back(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
  }
  for (const auto& p : scan.no_hits) {
    if (!isFinite(p)) continue;
    // Pushed beyond the range: the ray is then cleared up to the range and marks nothing.
    const double d = p.distanceTo(scan.origin);
    if (!(d > 0)) continue;
    const double s = (range + setup_.geometry.resolution) / d;
    cloud.push_back(static_cast<float>(scan.origin.x + s * (p.x - scan.origin.x)),
                    static_cast<float>(scan.origin.y + s * (p.y - scan.origin.y)),
                    static_cast<float>(scan.origin.z + s * (p.z - scan.origin.z)));
  }
  // What tree.insertPointCloud(cloud, origin, range) does, with the scan's voxels deduplicated
  // on the grid, the updates of voxels already clamped in their direction skipped and the rest
  // applied in one walk of the tree; each voxel is updated once, so its state right after its
  // update is its state after the scan.
  auto& keys = tree_->keys;
  keys.collect(tree, cloud, origin, range);
  const GridGeometry& g = setup_.geometry;
  std::vector<CellChange> col, vis, obs;
  const auto cellOf = [&](std::size_t idx) {
    const int i = static_cast<int>(idx % static_cast<std::size_t>(g.nx));
    const int j = static_cast<int>(idx / static_cast<std::size_t>(g.nx) % g.ny);
    const int k = static_cast<int>(idx / (static_cast<std::size_t>(g.nx) * g.ny));
    return std::array<int, 3>{i, j, k};
  };
  // The scan's voxels, but those already at the clamping bound their update moves towards
  // (updateNode would return unchanged there), in the tree's depth-first order. A voxel's
  // log-odds changes only by its own update, so that test gives the same before the batch as at
  // the voxel's turn.
  const float lo = tree.getClampingThresMinLog(), hi = tree.getClampingThresMaxLog();
  std::vector<VoxelUpdate>& batch = tree_->batch;
  batch.clear();
  for (std::size_t idx : keys.cells()) {
    const bool hit = keys.occupied(idx);
    if (tree_->clamped[idx] == (hit ? Tree::kClampedOccupied : Tree::kClampedFree)) continue;
    batch.push_back({mortonCode(tree_->grid.key(idx)), idx, hit});
  }
  constexpr std::size_t kOutside = std::numeric_limits<std::size_t>::max();
  const auto addOutside = [&](const octomap::OcTreeKey& key, bool hit) {
    const float update = hit ? tree.getProbHitLog() : tree.getProbMissLog();
    const octomap::OcTreeNode* node = tree.search(key);  // as updateNode's early return
    if (node &&
        ((update >= 0 && node->getLogOdds() >= hi) || (update <= 0 && node->getLogOdds() <= lo)))
      return;
    batch.push_back({mortonCode(key), kOutside, hit});
  };
  for (const auto& key : keys.outsideFree()) addOutside(key, false);
  for (const auto& key : keys.outsideOccupied()) addOutside(key, true);
  std::sort(batch.begin(), batch.end(),
            [](const VoxelUpdate& a, const VoxelUpdate& b) { return a.code < b.code; });
  tree.updateBatch(batch, [&](const VoxelUpdate& u, const octomap::OcTreeNode* node) {
    const std::size_t idx = u.idx;
    if (idx == kOutside) return;  // no cell
    const float l = node->getLogOdds();
    tree_->clamped[idx] = l <= lo   ? Tree::kClampedFree
                          : l >= hi ? Tree::kClampedOccupied
                                    : Tree::kNotClamped;
    const Cell now = tree.isNodeOccupied(node) ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
    if (known_.cellAtIndex(idx) == now) return;
    ++stats.octomap_changes;
    known_.setCellAtIndex(idx, now);
    const Cell c_col = collisionState(idx, now), c_vis = visibilityState(idx, now),
               c_obs = obstacleState(idx, now);
    const auto cell = cellOf(idx);
    if (collision_.grid().cellAtIndex(idx) != c_col)
      col.push_back({cell[0], cell[1], cell[2], c_col});
    if (visibility_.grid().cellAtIndex(idx) != c_vis)
      vis.push_back({cell[0], cell[1], cell[2], c_vis});
    if (obstacles_.grid().cellAtIndex(idx) != c_obs)
      obs.push_back({cell[0], cell[1], cell[2], c_obs});
  });
  stats.insert_ms = tic.Tac() * 1e3;

  tic.Tic();
  stats.collision_changes = col.size();
  stats.visibility_changes = vis.size();
  stats.obstacle_changes = obs.size();
  if (!col.empty()) stats.collision_cells = collision_.update(col).recomputedCells();
  if (!vis.empty()) stats.visibility_cells = visibility_.update(vis).recomputedCells();
  if (!obs.empty()) stats.obstacle_cells = obstacles_.update(obs).recomputedCells();
  stats.fields_ms = tic.Tac() * 1e3;
  return stats;
}

double OnlineMap::knownFraction(const mrpt::math::TBoundingBox& box) const {
  const GridGeometry& g = setup_.geometry;
  std::size_t total = 0, known = 0;
  const auto lo = g.cellOf(box.min), hi = g.cellOf(box.max);
  for (int k = std::max(0, lo[2]); k <= std::min(g.nz - 1, hi[2]); ++k)
    for (int j = std::max(0, lo[1]); j <= std::min(g.ny - 1, hi[1]); ++j)
      for (int i = std::max(0, lo[0]); i <= std::min(g.nx - 1, hi[0]); ++i) {
        const auto c = g.cellCenter(i, j, k);
        if (c.x < box.min.x || c.y < box.min.y || c.z < box.min.z || c.x > box.max.x ||
            c.y > box.max.y || c.z > box.max.z)
          continue;
        ++total;
        known += known_.cell(i, j, k) != OccupancyGrid::kUnknown;
      }
  return total == 0 ? 0.0 : static_cast<double>(known) / static_cast<double>(total);
}

std::size_t OnlineMap::octomapLeaves() const { return tree_->octree.getNumLeafNodes(); }

const octomap::OcTree& OnlineMap::octree() const { return tree_->octree; }

}  // namespace cinechaser
