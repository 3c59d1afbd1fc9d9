#include <cinechaser/core/Options.h>
#include <cinechaser/world/MappingOptions.h>
#include <cinechaser/world/OnlineMap.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "ScanKeys.h"

#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

constexpr double kRes = 0.1;
constexpr double kRange = 3.0;
constexpr double kInset = 1e-4;  // [m] a return lies this far inside the surface

struct Box {
  mrpt::math::TPoint3D lo, hi;
};
const Box kBox{{1.0, -0.5, 0.0}, {1.6, 0.5, 1.2}};

GridGeometry worldGeometry() {
  return GridGeometry::covering({-1.0, -1.5, 0.0}, {3.0, 1.5, 1.6}, kRes);
}

/// The true grid: occupied where a cell centre lies in the box.
OccupancyGrid trueGrid() {
  OccupancyGrid grid(worldGeometry());
  const GridGeometry& g = grid.geometry();
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        if (c.x > kBox.lo.x && c.x < kBox.hi.x && c.y > kBox.lo.y && c.y < kBox.hi.y &&
            c.z > kBox.lo.z && c.z < kBox.hi.z)
          grid.setCell(i, j, k, OccupancyGrid::kOccupied);
      }
  return grid;
}

/// Ray o + t d (|d| = 1) against the box by slabs: the entry t, or -1 when it misses.
double rayBox(const mrpt::math::TPoint3D& o, const mrpt::math::TPoint3D& d) {
  double t0 = 0, t1 = 1e9;
  const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
  const double lo[3] = {kBox.lo.x, kBox.lo.y, kBox.lo.z}, hi[3] = {kBox.hi.x, kBox.hi.y, kBox.hi.z};
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dd[a]) < 1e-12) {
      if (oo[a] < lo[a] || oo[a] > hi[a]) return -1;
      continue;
    }
    double ta = (lo[a] - oo[a]) / dd[a], tb = (hi[a] - oo[a]) / dd[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : -1;
}

/// A scan of `rays` random directions from `o` against the box (independent of the simulator's
/// sensor: analytic intersection).
RangeScan scanFrom(const mrpt::math::TPoint3D& o, int rays, std::mt19937& rng) {
  RangeScan s;
  s.origin = o;
  std::normal_distribution<double> n(0, 1);
  for (int r = 0; r < rays; ++r) {
    mrpt::math::TPoint3D d(n(rng), n(rng), 0.3 * n(rng));
    d *= 1.0 / d.norm();
    const double t = rayBox(o, d);
    if (t >= 0 && t + kInset <= kRange)
      s.hits.push_back(o + d * (t + kInset));
    else
      s.no_hits.push_back(o + d * kRange);
  }
  return s;
}

OnlineMapSetup setupFor(const mrpt::math::TPoint3D& start) {
  OnlineMapSetup s;
  s.geometry = worldGeometry();
  s.start = start;
  s.start_bubble = 0.5;
  s.max_range = kRange;
  s.esdf.max_distance = 5.0;
  return s;
}

void expectFieldsExact(const OnlineMap& map, const OnlineMapSetup& setup) {
  const Esdf col = Esdf::compute(map.collisionGrid(), setup.collisionOptions());
  const Esdf vis = Esdf::compute(map.visibilityGrid(), setup.visibilityOptions());
  const Esdf obs = Esdf::compute(map.obstacleGrid(), setup.obstacleOptions());
  ASSERT_EQ(col.data().size(), map.collisionField().data().size());
  ASSERT_EQ(obs.data().size(), map.obstacleField().data().size());
  std::size_t bad_col = 0, bad_vis = 0, bad_obs = 0;
  for (std::size_t n = 0; n < col.data().size(); ++n) {
    bad_col += col.data()[n] != map.collisionField().data()[n];
    bad_vis += vis.data()[n] != map.visibilityField().data()[n];
    bad_obs += obs.data()[n] != map.obstacleField().data()[n];
  }
  EXPECT_EQ(bad_col, 0u);
  EXPECT_EQ(bad_vis, 0u);
  EXPECT_EQ(bad_obs, 0u);
}

TEST(OnlineMap, StartsUnknownAndConservativeWithAFreeBubbleAtTheStart) {
  const mrpt::math::TPoint3D start(-0.5, 0.0, 0.8);
  const OnlineMapSetup setup = setupFor(start);
  OnlineMap map(setup);
  const GridGeometry& g = setup.geometry;
  std::size_t bubble = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        ASSERT_EQ(map.knownGrid().cell(i, j, k), OccupancyGrid::kUnknown);
        const bool in_bubble = g.cellCenter(i, j, k).distanceTo(start) <= setup.start_bubble;
        bubble += in_bubble;
        EXPECT_EQ(map.collisionGrid().cell(i, j, k),
                  in_bubble ? OccupancyGrid::kFree : OccupancyGrid::kOccupied);
        EXPECT_EQ(map.visibilityGrid().cell(i, j, k), OccupancyGrid::kOccupied);
        EXPECT_EQ(map.obstacleGrid().cell(i, j, k), OccupancyGrid::kFree);
      }
  EXPECT_GT(bubble, 400u);  // (4/3) pi 5^3 cells
  EXPECT_GT(map.collisionField().distance(start), 0.4);
  EXPECT_DOUBLE_EQ(map.knownFraction({g.min, g.max()}), 0.0);
  expectFieldsExact(map, setup);
}

/// The fields' caps [m]: (esdf.max_distance, collision_inside_cap, obstacle_cap), the first
/// beyond the grid (windows as long as the lines) or a few cells; 0: the first.
class OnlineMapCapped : public ::testing::TestWithParam<std::tuple<double, double, double>> {};

TEST_P(OnlineMapCapped, ScansAgreeWithTheTrueGridWhereSeenAndFieldsStayExact) {
  const OccupancyGrid truth = trueGrid();
  const mrpt::math::TPoint3D start(-0.5, 0.0, 0.8);
  OnlineMapSetup setup = setupFor(start);
  std::tie(setup.esdf.max_distance, setup.collision_inside_cap, setup.obstacle_cap) = GetParam();
  OnlineMap map(setup);
  std::mt19937 rng(11);
  const std::vector<mrpt::math::TPoint3D> origins = {
      start, {0.0, -1.0, 0.6}, {0.3, 1.1, 1.0}, {2.4, 0.0, 1.4}, {2.2, -1.2, 0.3}};
  std::size_t changed = 0;
  for (const auto& o : origins) {
    const MapUpdateStats st = map.insert(scanFrom(o, 3000, rng));
    changed += st.collision_changes;
    EXPECT_GT(st.octomap_changes, 0u);
    expectFieldsExact(map, setup);
  }
  EXPECT_GT(changed, 1000u);
  const GridGeometry& g = setup.geometry;
  std::size_t known = 0, known_occupied = 0, mismatched = 0, unknown = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto state = map.knownGrid().cell(i, j, k);
        const bool in_bubble = g.cellCenter(i, j, k).distanceTo(start) <= setup.start_bubble;
        if (state == OccupancyGrid::kUnknown) {
          ++unknown;
          EXPECT_EQ(map.collisionGrid().cell(i, j, k),
                    in_bubble ? OccupancyGrid::kFree : OccupancyGrid::kOccupied);
          EXPECT_EQ(map.visibilityGrid().cell(i, j, k), OccupancyGrid::kOccupied);
          EXPECT_EQ(map.obstacleGrid().cell(i, j, k), OccupancyGrid::kFree);
          continue;
        }
        ++known;
        known_occupied += state == OccupancyGrid::kOccupied;
        mismatched += state != truth.cell(i, j, k);
        EXPECT_EQ(map.collisionGrid().cell(i, j, k), state);
        EXPECT_EQ(map.visibilityGrid().cell(i, j, k), state);
        EXPECT_EQ(map.obstacleGrid().cell(i, j, k), state);
      }
  EXPECT_GT(known, g.size() / 4);
  EXPECT_GT(unknown, 0u);  // inside the box, and beyond the range
  // The box (6 x 10 x 12 cells) has 400 surface cells; the five origins see over half of them.
  EXPECT_GT(known_occupied, 200u);
  EXPECT_EQ(mismatched, 0u) << "of " << known << " known cells";
  const double f = map.knownFraction({g.min, g.max()});
  EXPECT_NEAR(f, static_cast<double>(known) / static_cast<double>(g.size()), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Caps, OnlineMapCapped,
                         ::testing::Values(std::make_tuple(5.0, 0.0, 0.0),
                                           std::make_tuple(0.25, 0.0, 0.0),
                                           std::make_tuple(5.0, 2 * kRes, 0.5 + 4 * kRes),
                                           std::make_tuple(0.6, 1.5 * kRes, 0.35)));

TEST(OnlineMap, TheCollisionInsideCapAndTheObstacleCapKeepWhatTheReadersRead) {
  // The collision field with an inside cap of 2 cells against the one without: equal wherever
  // either is >= 0 (a capped cell has no free cell among its 26 neighbours, so every
  // interpolation cube holding it is all negative), hence every test phi >= level >= 0 agrees.
  // The seen-obstacle field capped at eps + 4 cells against the one without: values and
  // gradients equal wherever either is below eps + 2 cells (a cube holding a capped centre
  // interpolates values above cap - sqrt(3) cells).
  const mrpt::math::TPoint3D start(-0.5, 0.0, 0.8);
  OnlineMapSetup wide = setupFor(start), capped = setupFor(start);
  capped.collision_inside_cap = 2 * kRes;
  constexpr double kEps = 0.5;
  capped.obstacle_cap = kEps + 4 * kRes;
  OnlineMap a(wide), b(capped);
  std::mt19937 rng(5), scans_a(17), scans_b(17);
  const std::vector<mrpt::math::TPoint3D> origins = {start, {0.0, -1.0, 0.6}, {2.4, 0.0, 1.4}};
  const GridGeometry& g = wide.geometry;
  std::uniform_real_distribution<double> ux(g.min.x, g.max().x), uy(g.min.y, g.max().y),
      uz(g.min.z, g.max().z);
  std::size_t compared_col = 0, compared_obs = 0, capped_seen = 0;
  for (const auto& o : origins) {
    a.insert(scanFrom(o, 3000, scans_a));
    b.insert(scanFrom(o, 3000, scans_b));
    ASSERT_EQ(a.collisionGrid().data(), b.collisionGrid().data());
    for (int n = 0; n < 20000; ++n) {
      const mrpt::math::TPoint3D p(ux(rng), uy(rng), uz(rng));
      const double ca = a.collisionField().distance(p), cb = b.collisionField().distance(p);
      capped_seen += ca != cb;
      if (ca >= 0 || cb >= 0) {
        ++compared_col;
        ASSERT_EQ(ca, cb) << p.asString();
      } else {
        ASSERT_LT(cb, 0) << p.asString();
      }
      Eigen::Vector3d ga, gb;
      const double oa = a.obstacleField().distanceAndGradient(p, &ga);
      const double ob = b.obstacleField().distanceAndGradient(p, &gb);
      if (oa < kEps + 2 * kRes || ob < kEps + 2 * kRes) {
        ++compared_obs;
        ASSERT_EQ(oa, ob) << p.asString();
        ASSERT_EQ(ga, gb) << p.asString();
      } else {
        ASSERT_GE(ob, kEps + 2 * kRes) << p.asString();
      }
    }
  }
  EXPECT_GT(compared_col, 1000u);
  EXPECT_GT(compared_obs, 1000u);
  EXPECT_GT(capped_seen, 1000u);  // the caps bite elsewhere
}

/// Random rays that are no world: from a few origins to points anywhere in a box larger than the
/// grid (some beyond the range, some outside the grid, many crossing earlier rays' ends), so
/// voxels get hit and free updates in turn, flip, and clamp in both directions.
RangeScan randomScan(const std::vector<mrpt::math::TPoint3D>& origins, int rays,
                     std::mt19937& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, origins.size() - 1);
  std::uniform_real_distribution<double> x(-2.0, 4.0), y(-2.5, 2.5), z(-0.5, 2.1), u(0, 1);
  RangeScan s;
  s.origin = origins[pick(rng)];
  for (int r = 0; r < rays; ++r) {
    const mrpt::math::TPoint3D p(x(rng), y(rng), z(rng));
    (u(rng) < 0.8 ? s.hits : s.no_hits).push_back(p);
  }
  return s;
}

/// The point cloud OcTree::insertPointCloud is given for a scan: the hits, and the no-return
/// points pushed beyond the range (the ray is cleared up to the range), as mapping.md states.
octomap::Pointcloud cloudOf(const RangeScan& s, double range, double res) {
  octomap::Pointcloud c;
  for (const auto& p : s.hits)
    c.push_back(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
  for (const auto& p : s.no_hits) {
    const double f = (range + res) / p.distanceTo(s.origin);
    const auto q = s.origin + (p - s.origin) * f;
    c.push_back(static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z));
  }
  return c;
}

octomap::point3d originOf(const RangeScan& s) {
  return {static_cast<float>(s.origin.x), static_cast<float>(s.origin.y),
          static_cast<float>(s.origin.z)};
}

using KeyTuple = std::tuple<int, int, int>;
KeyTuple tupleOf(const octomap::OcTreeKey& k) { return {k[0], k[1], k[2]}; }

TEST(ScanKeys, EqualOctomapsComputeUpdateOnRandomScans) {
  const GridGeometry g = worldGeometry();
  octomap::OcTree tree(kRes);
  const online_detail::KeyGrid grid(g, tree);
  online_detail::ScanKeys keys(grid);
  std::mt19937 rng(23);
  const std::vector<mrpt::math::TPoint3D> origins = {
      {-0.5, 0.0, 0.8}, {2.4, 1.2, 0.1}, {0.05, 0.05, 1.55}};
  std::size_t outside = 0, occupied = 0, inside = 0;
  for (int scan = 0; scan < 6; ++scan) {
    const RangeScan s = randomScan(origins, 1500, rng);
    const octomap::Pointcloud cloud = cloudOf(s, kRange, kRes);
    octomap::KeySet ref_free, ref_occupied;
    tree.computeUpdate(cloud, originOf(s), ref_free, ref_occupied, kRange);
    keys.collect(tree, cloud, originOf(s), kRange);
    std::set<KeyTuple> free, occ;
    for (std::size_t idx : keys.cells()) {
      std::size_t back = 0;
      ASSERT_TRUE(grid.index(grid.key(idx), back));
      ASSERT_EQ(back, idx);
      EXPECT_TRUE((keys.occupied(idx) ? occ : free).insert(tupleOf(grid.key(idx))).second);
    }
    inside += keys.cells().size();
    for (const auto& k : keys.outsideFree()) EXPECT_TRUE(free.insert(tupleOf(k)).second);
    for (const auto& k : keys.outsideOccupied()) EXPECT_TRUE(occ.insert(tupleOf(k)).second);
    outside += keys.outsideFree().size() + keys.outsideOccupied().size();
    occupied += occ.size();
    std::set<KeyTuple> ref_f, ref_o;
    for (const auto& k : ref_free) ref_f.insert(tupleOf(k));
    for (const auto& k : ref_occupied) ref_o.insert(tupleOf(k));
    EXPECT_EQ(free, ref_f) << "scan " << scan;
    EXPECT_EQ(occ, ref_o) << "scan " << scan;
  }
  EXPECT_GT(inside, 10000u);
  EXPECT_GT(outside, 1000u);
  EXPECT_GT(occupied, 3000u);
}

/// Every node of both trees (inner ones included) in iteration order: key, depth, log-odds.
void expectSameTree(const octomap::OcTree& a, const octomap::OcTree& b) {
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.getNumLeafNodes(), b.getNumLeafNodes());
  auto ia = a.begin_tree(), ib = b.begin_tree();
  std::size_t n = 0, bad = 0;
  for (; ia != a.end_tree() && ib != b.end_tree(); ++ia, ++ib, ++n)
    bad += !(ia.getKey() == ib.getKey()) || ia.getDepth() != ib.getDepth() ||
           ia->getLogOdds() != ib->getLogOdds();
  EXPECT_TRUE(ia == a.end_tree() && ib == b.end_tree());
  EXPECT_EQ(bad, 0u) << "of " << n << " nodes";
}

TEST(OnlineMap, OctreeIsNodeForNodeTheOneInsertPointCloudBuilds) {
  OnlineMapSetup setup = setupFor({-0.5, 0.0, 0.8});
  OnlineMap map(setup);
  octomap::OcTree reference(kRes);
  std::mt19937 rng(31);
  const std::vector<mrpt::math::TPoint3D> origins = {{-0.5, 0.0, 0.8}, {2.0, -1.0, 1.0}};
  // Ends hit by every scan: they clamp occupied, and the other scans' rays cross them.
  const RangeScan fixed = randomScan(origins, 400, rng);
  const GridGeometry& g = setup.geometry;
  std::size_t flips = 0;
  for (int scan = 0; scan < 12; ++scan) {
    RangeScan s = randomScan(origins, 1200, rng);
    s.hits.insert(s.hits.end(), fixed.hits.begin(), fixed.hits.end());
    reference.insertPointCloud(cloudOf(s, kRange, kRes), originOf(s), kRange);
    flips += map.insert(s).octomap_changes;
    expectSameTree(map.octree(), reference);
    // Each cell's state is its voxel's in the reference (unknown where it has none).
    std::size_t bad = 0;
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const auto c = g.cellCenter(i, j, k);
          const octomap::OcTreeNode* node = reference.search(c.x, c.y, c.z);
          const auto want = !node                            ? OccupancyGrid::kUnknown
                            : reference.isNodeOccupied(node) ? OccupancyGrid::kOccupied
                                                             : OccupancyGrid::kFree;
          bad += map.knownGrid().cell(i, j, k) != want;
        }
    EXPECT_EQ(bad, 0u) << "scan " << scan;
    expectFieldsExact(map, setup);
  }
  // Voxels clamped at either bound are updated the other way later on.
  std::size_t at_min = 0, at_max = 0;
  for (auto it = reference.begin_leafs(); it != reference.end_leafs(); ++it) {
    at_min += it->getLogOdds() <= reference.getClampingThresMinLog();
    at_max += it->getLogOdds() >= reference.getClampingThresMaxLog();
  }
  EXPECT_GT(at_min, 100u);
  EXPECT_GT(at_max, 100u);
  EXPECT_GT(flips, static_cast<std::size_t>(g.size() / 4));
}

TEST(OnlineMap, FieldCapOptionIsValidated) {
  MappingOptions o;
  o.field_cap = 0;
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { o.validate("mapping"); },
                                                  {"[mapping] field_cap = 0"}));
  o.field_cap = 4;
  EXPECT_NO_THROW(o.validate("mapping"));
}

TEST(OnlineMap, PriorIsUsedUntilSeenAndSeeingOverridesIt) {
  const OccupancyGrid truth = trueGrid();
  OccupancyGrid prior(worldGeometry(), OccupancyGrid::kFree);  // a prior without the box
  OnlineMapSetup setup = setupFor({-0.5, 0, 0.8});
  setup.prior = &prior;
  OnlineMap map(setup);
  EXPECT_EQ(map.collisionGrid().countOccupied(), 0u);
  EXPECT_DOUBLE_EQ(map.knownFraction({setup.geometry.min, setup.geometry.max()}), 1.0);
  const auto face = worldGeometry().cellOf({1.05, 0.0, 0.65});
  EXPECT_EQ(map.collisionGrid().cell(face[0], face[1], face[2]), OccupancyGrid::kFree);
  std::mt19937 rng(5);
  map.insert(scanFrom({-0.5, 0, 0.8}, 4000, rng));
  EXPECT_EQ(map.collisionGrid().cell(face[0], face[1], face[2]), OccupancyGrid::kOccupied);
  EXPECT_LT(map.collisionField().distance({1.05, 0.0, 0.65}), 0.0);
  expectFieldsExact(map, setup);
}

TEST(OnlineMap, VisibilityIgnoredCellsStayFreeForVisibilityOnly) {
  OnlineMapSetup setup = setupFor({-0.5, 0, 0.8});
  const GridGeometry& g = setup.geometry;
  setup.visibility_ignored.assign(g.size(), 0);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) setup.visibility_ignored[g.index(i, j, 0)] = 1;
  OnlineMap map(setup);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      EXPECT_EQ(map.visibilityGrid().cell(i, j, 0), OccupancyGrid::kFree);
      EXPECT_EQ(map.collisionGrid().cell(i, j, 0), OccupancyGrid::kOccupied);
    }
}

TEST(OnlineMap, BadSetupAndScanAreRejectedWithTheReason) {
  OnlineMapSetup setup = setupFor({0, 0, 0.8});
  setup.geometry.min.x += 0.05;
  try {
    OnlineMap bad(setup);
    FAIL() << "misaligned grid accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not a multiple of its resolution"), std::string::npos)
        << e.what();
  }
  setup = setupFor({0, 0, 0.8});
  OccupancyGrid small(GridGeometry::covering({0, 0, 0}, {1, 1, 1}, kRes));
  setup.prior = &small;
  EXPECT_THROW(OnlineMap{setup}, std::invalid_argument);
  setup = setupFor({0, 0, 0.8});
  setup.max_range = 0;
  EXPECT_THROW(OnlineMap{setup}, std::invalid_argument);
  OnlineMap map(setupFor({0, 0, 0.8}));
  RangeScan s;
  s.origin.x = std::nan("");
  EXPECT_THROW(map.insert(s), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
