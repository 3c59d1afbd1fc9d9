#include <cinechaser/preplanning/Preplanner.h>
#include <cinechaser/world/SegmentClearance.h>
#include <cinechaser/world/Visibility.h>
#include <gtest/gtest.h>

#include "TestWorlds.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

using testing_worlds::Block;
using testing_worlds::World;
using V3 = Eigen::Vector3d;

constexpr double kGeomTol = 1e-9;  // [m] exact geometric relations (lattice points, distances)
constexpr double kCostTol = 1e-9;  // [-] the same optimum computed two ways by the preplanner
constexpr double kRefTol =
    2e-4;  // [-] relative: preplanner cost vs the independent dense quadrature
constexpr int kRefSubintervals = 256;  // composite 3-point Gauss per edge in the reference integral

constexpr PreplanOptions::Search kSearches[] = {PreplanOptions::Search::kBounded,
                                                PreplanOptions::Search::kExhaustive};

V3 e(const mrpt::math::TPoint3D& p) { return {p.x, p.y, p.z}; }
mrpt::math::TPoint3D tp(const V3& v) { return {v.x(), v.y(), v.z()}; }

const World& streetWorld() {
  static const World w = testing_worlds::makeWorld(
      V3(0, 0, 0), V3(14, 14, 6), 0.1,
      {Block{V3(3, 8.5, 0), V3(4, 10, 4)}, Block{V3(6, 3, 0), V3(8, 5, 3)},
       Block{V3(9, 7.5, 0), V3(9.5, 8, 5)}, Block{V3(5, 5.8, 3.3), V3(6, 6.6, 4.3)},
       Block{V3(4.6, 8.2, 0), V3(5.2, 8.8, 2.5)}});
  return w;
}

PreplanInput streetInput(const World& w) {
  PreplanInput in;
  in.chaser = {2.0, 5.5, 2.0};
  in.target_start = mrpt::math::TPoint3D{3.5, 7.0, 1.0};
  for (int k = 1; k <= 4; ++k) in.targets.push_back({3.5 + 1.0 * k, 7.0, 1.0});
  in.collision = &w.collision;
  in.visibility = &w.visibility;
  return in;
}

void expectViewpointProperties(const PreplanInput& in, const PreplanOptions& o,
                               const PreplanResult& r, double d_l, double d_u) {
  ASSERT_EQ(r.viewpoints.size(), in.targets.size());
  V3 prev = e(in.chaser);
  for (std::size_t k = 0; k < r.viewpoints.size(); ++k) {
    const V3 v = e(r.viewpoints[k]), t = e(in.targets[k]);
    const double d = (v - t).norm();
    EXPECT_GE(d, d_l - kGeomTol) << "k=" << k + 1;
    EXPECT_LE(d, d_u + kGeomTol) << "k=" << k + 1;
    const double elev = std::asin((v.z() - t.z()) / d);
    EXPECT_GE(elev, o.elevation_min - kGeomTol);
    EXPECT_LE(elev, o.elevation_max + kGeomTol);
    EXPECT_GE(v.z(), o.min_altitude);
    EXPECT_LE(v.z(), o.max_altitude);
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(v[a] / o.resolution, std::round(v[a] / o.resolution), kGeomTol);
    if (r.status == PreplanStatus::kOptimal) {
      EXPECT_GT(visibility(*in.visibility, tp(v), tp(t)), o.visibility_threshold) << "k=" << k + 1;
    }
    EXPECT_GE(in.collision->distance(tp(v)), o.r_safe);
    EXPECT_LE((v - prev).norm(), o.d_max + kGeomTol);
    EXPECT_GE(segmentMinDistance(*in.collision, prev, v), o.r_safe) << "segment " << k + 1;
    prev = v;
  }
}

TEST(Preplanner, StreetScenarioMeetsEveryConstraint) {
  const World& w = streetWorld();
  const PreplanInput in = streetInput(w);
  PreplanOptions o;
  const PreplanResult r = preplan(in, o);
  ASSERT_EQ(r.status, PreplanStatus::kOptimal) << r.statusString();
  expectViewpointProperties(in, o, r, o.d_l, o.d_u);
  EXPECT_NEAR(r.cost, r.terms.total(), kCostTol * std::max(1.0, r.cost));
  ASSERT_EQ(r.layers.size(), 4u);
  for (const auto& l : r.layers) {
    EXPECT_GT(l.nodes, 0u);
    EXPECT_EQ(l.shell_points, l.rejected_elevation + l.rejected_bounds + l.rejected_clearance +
                                  l.rejected_visibility + l.pruned_candidates + l.nodes);
    EXPECT_LE(l.evaluated + l.pruned_by_bound, l.pairs_in_range);
  }
  // The stored graph holds the optimum: a plain forward DP over it finds the same path.
  std::vector<mrpt::graphs::TNodeID> path;
  EXPECT_NEAR(searchLayeredGraph(r.graph, r.nodes, &path), r.cost, kCostTol * r.cost);
  EXPECT_EQ(path, r.optimal_path);
  // Every kept edge of the graph keeps r_safe.
  for (const auto& [ids, edge] : r.graph.edges) {
    const V3 a = e(r.nodes[ids.first].position), b = e(r.nodes[ids.second].position);
    ASSERT_GE(segmentMinDistance(w.collision, a, b), o.r_safe);
    ASSERT_LE((a - b).norm(), o.d_max + kGeomTol);
    ASSERT_EQ(r.nodes[ids.second].layer, r.nodes[ids.first].layer + 1);
  }
}

TEST(Preplanner, PruningKeepsTheOptimum) {
  const World& w = streetWorld();
  const PreplanInput in = streetInput(w);
  for (double w_v : {1.0, 5.0}) {
    for (const auto variant :
         {PreplanOptions::CostVariant::kPaper, PreplanOptions::CostVariant::kReferenceCode}) {
      for (const auto search : kSearches) {
        PreplanOptions o;
        o.w_v = w_v;
        o.cost = variant;
        o.search = search;
        const PreplanResult pruned = preplan(in, o);
        o.prune_by_bounds = false;
        const PreplanResult full = preplan(in, o);
        ASSERT_EQ(pruned.status, PreplanStatus::kOptimal);
        ASSERT_EQ(full.status, PreplanStatus::kOptimal);
        EXPECT_FALSE(pruned.budget_limited);
        EXPECT_DOUBLE_EQ(pruned.lower_bound, pruned.cost);
        EXPECT_NEAR(pruned.cost, full.cost, kCostTol * full.cost)
            << toString(variant) << " w_v=" << w_v << " " << toString(search);
        if (search == PreplanOptions::Search::kBounded) {
          // The dive's path is feasible, so it costs at least the optimum.
          EXPECT_GE(pruned.incumbent_cost, pruned.cost * (1 - kCostTol));
        }
        EXPECT_GT(pruned.totalPrunedByBound(), 0u);
        EXPECT_LT(pruned.totalEdges(), full.totalEdges());
        // Pruned runs leave the psi of irrelevant nodes unchecked; the checked ones agree.
        std::size_t unchecked = 0;
        for (const auto& l : pruned.layers) unchecked += l.unchecked_visibility;
        EXPECT_GT(unchecked, 0u);
        std::size_t skipped = 0;
        for (const auto& l : pruned.layers) skipped += l.pruned_candidates;
        // The bounded search scans only the candidates of layer k within k d_max of v_0 (the
        // others are on no path); the exhaustive one lists them all.
        // Of those it tests (node or pruned candidate) every one whose tracking term alone
        // does not exceed the incumbent's cost (the others are skipped as a block, untested).
        std::size_t in_reach = full.totalNodes(), needed = full.totalNodes();
        if (search == PreplanOptions::Search::kBounded) {
          in_reach = needed = 0;
          for (const auto& n : full.nodes) {
            if (n.layer == 0 ||
                (e(n.position) - e(in.chaser)).norm() > n.layer * o.d_max + kGeomTol)
              continue;
            ++in_reach;
            const double d = (e(n.position) - e(in.targets[n.layer - 1])).norm();
            if (o.w_d * (d - o.d_des) * (d - o.d_des) <= pruned.incumbent_cost * (1 + kCostTol))
              ++needed;
          }
          EXPECT_LT(in_reach, full.totalNodes());
        }
        EXPECT_LE(needed, pruned.totalNodes() + skipped);
        EXPECT_GE(in_reach, pruned.totalNodes() - unchecked);
      }
    }
  }
}

World denseWorld(unsigned seed, const V3& chaser, const std::vector<V3>& path) {
  std::mt19937 rng(seed);
  std::vector<V3> keep = path;
  keep.push_back(chaser);
  return testing_worlds::makeWorld(
      V3(0, 0, 0), V3(12, 12, 5), 0.1,
      testing_worlds::randomBlocks(rng, V3(0, 0, 0), V3(12, 12, 5), 40, keep, 0.6));
}

PreplanInput denseInput(const World& w, const V3& chaser, const std::vector<V3>& path) {
  PreplanInput in;
  in.chaser = tp(chaser);
  in.target_start = tp(path[0]);
  for (std::size_t k = 1; k < path.size(); ++k) in.targets.push_back(tp(path[k]));
  in.collision = &w.collision;
  in.visibility = &w.visibility;
  return in;
}

/// The chaser's start and the target's path of the dense-world cases.
V3 denseChaser() { return V3(3.0, 3.0, 2.0); }
std::vector<V3> densePath() {
  std::vector<V3> path;
  for (int k = 0; k <= 4; ++k) path.push_back(V3(4.0 + 0.9 * k, 5.0 + 0.4 * k, 1.0));
  return path;
}

/// The optimum of a dense case over the full graph, bounds off: what the pruned searches match.
PreplanResult unprunedOptimum(const PreplanInput& in) {
  PreplanOptions o;
  o.prune_by_bounds = false;
  return preplan(in, o);
}

TEST(Preplanner, PruningKeepsTheOptimumInDenseWorlds) {
  const V3 chaser = denseChaser();
  const std::vector<V3> path = densePath();
  constexpr unsigned kFirstSeed = 11, kLastSeed = 13;
  constexpr int kMinCompared = 2;  // worlds with a path whose optimum is compared
  int compared = 0;
  for (unsigned seed = kFirstSeed; seed <= kLastSeed; ++seed) {
    const World w = denseWorld(seed, chaser, path);
    const PreplanInput in = denseInput(w, chaser, path);
    const PreplanResult full = unprunedOptimum(in);
    PreplanOptions o;
    for (const auto search : kSearches) {
      o.prune_by_bounds = true;
      o.search = search;
      const PreplanResult pruned = preplan(in, o);
      ASSERT_EQ(pruned.status, full.status) << "seed " << seed << " " << toString(search);
      if (!full.usable()) continue;
      ++compared;
      EXPECT_NEAR(pruned.cost, full.cost, kCostTol * full.cost)
          << "seed " << seed << " " << toString(search);
      std::size_t pruned_nodes = 0;
      for (const auto& l : pruned.layers) pruned_nodes += l.pruned_nodes + l.pruned_candidates;
      EXPECT_GT(pruned_nodes + pruned.totalPrunedByBound(), 0u);
    }
  }
  EXPECT_GE(compared, 2 * kMinCompared) << "too few dense worlds had a path: nothing was compared";
}

TEST(Preplanner, DeferredClearanceKeepsTheOptimumAndThePath) {
  // Without keep_graph the bounded search checks the clearance of a node's cheapest costed
  // edge only; a blocked one must give way to the next cheapest, not to none or to itself.
  const V3 chaser = denseChaser();
  const std::vector<V3> path = densePath();
  constexpr unsigned kFirstSeed = 11, kLastSeed = 16;
  int compared = 0;
  std::size_t blocked = 0;  // cheapest costed edges found blocked by the deferred check
  for (unsigned seed = kFirstSeed; seed <= kLastSeed; ++seed) {
    const World w = denseWorld(seed, chaser, path);
    const PreplanInput in = denseInput(w, chaser, path);
    const PreplanResult full = unprunedOptimum(in);
    PreplanOptions o;
    o.prune_by_bounds = true;
    o.search = PreplanOptions::Search::kBounded;
    const PreplanResult checked = preplan(in, o);  // keep_graph: every improving edge checked
    o.keep_graph = false;
    const PreplanResult deferred = preplan(in, o);
    ASSERT_EQ(deferred.status, full.status) << "seed " << seed;
    ASSERT_EQ(deferred.status, checked.status) << "seed " << seed;
    if (!full.usable()) continue;
    ++compared;
    EXPECT_NEAR(deferred.cost, full.cost, kCostTol * full.cost) << "seed " << seed;
    EXPECT_EQ(deferred.cost, checked.cost) << "seed " << seed;
    ASSERT_EQ(deferred.viewpoints.size(), checked.viewpoints.size());
    V3 prev = chaser;
    for (std::size_t k = 0; k < deferred.viewpoints.size(); ++k) {
      const V3 v = e(deferred.viewpoints[k]);
      EXPECT_EQ(v, e(checked.viewpoints[k])) << "seed " << seed << " viewpoint " << k + 1;
      EXPECT_GE(segmentMinDistance(*in.collision, prev, v), o.r_safe)
          << "seed " << seed << " segment " << k + 1;
      prev = v;
    }
    std::size_t evaluated_checked = 0, evaluated_deferred = 0;
    for (const auto& l : checked.layers) evaluated_checked += l.evaluated;
    for (const auto& l : deferred.layers) {
      evaluated_deferred += l.evaluated;
      blocked += l.rejected_edge_clearance;
    }
    // The same edges are costed; only their clearance checks are saved.
    EXPECT_EQ(evaluated_deferred, evaluated_checked) << "seed " << seed;
  }
  EXPECT_GE(compared, 2) << "too few dense worlds had a path: nothing was compared";
  EXPECT_GT(blocked, 0u) << "no cheapest edge was blocked: the fallback was not exercised";
}

/// Random dense worlds with the footage cost and a camera whose window the chaser starts far
/// from: many constraint levels have no path, and the dive finds none on them (in world 25
/// the dive gets stuck on levels that have a path).
struct HardCase {
  unsigned seed;
  double pitch_down_deg;
  double chaser_z;
};
constexpr HardCase kHardCases[] = {{11, 10, 4.5}, {12, 10, 4.5}, {13, 30, 0.8}, {14, 30, 4.5},
                                   {15, 5, 4.0},  {16, 40, 0.8}, {25, 10, 2.0}, {25, 10, 4.5}};

TEST(Preplanner, FeasibilityPassKeepsEveryStatusAndOptimum) {
  std::vector<V3> path;
  for (int k = 0; k <= 4; ++k) path.push_back(V3(4.0 + 0.9 * k, 5.0 + 0.4 * k, 1.0));
  std::size_t proofs = 0, paths = 0, coarse_paths = 0, backtracks = 0, relaxed = 0, compared = 0;
  for (const HardCase& hc : kHardCases) {
    const V3 chaser(3.0, 3.0, hc.chaser_z);
    const World w = denseWorld(hc.seed, chaser, path);
    PreplanInput in = denseInput(w, chaser, path);
    CameraOptions camera;
    camera.pitch_down = hc.pitch_down_deg * M_PI / 180;
    in.camera = &camera;
    PreplanOptions o;
    o.resolution = 0.2;
    o.d_u = 3.0;
    o.relaxed_d_u = 4.0;
    o.search = PreplanOptions::Search::kExhaustive;
    const PreplanResult exhaustive = preplan(in, o);
    o.search = PreplanOptions::Search::kBounded;
    const PreplanResult bounded = preplan(in, o);
    const std::string what = "seed " + std::to_string(hc.seed) + ": " + bounded.statusString() +
                             " / " + exhaustive.statusString();
    ASSERT_EQ(bounded.status, exhaustive.status) << what;
    proofs += bounded.timings.feasibility_proofs;
    paths += bounded.timings.feasibility_paths;
    coarse_paths += bounded.timings.feasibility_coarse_paths;
    backtracks += bounded.timings.dive_backtracks;
    relaxed += bounded.status != PreplanStatus::kOptimal;
    EXPECT_FALSE(bounded.budget_limited) << what;
    if (!exhaustive.usable()) continue;
    ++compared;
    EXPECT_NEAR(bounded.cost, exhaustive.cost, kCostTol * exhaustive.cost) << what;
    EXPECT_DOUBLE_EQ(bounded.lower_bound, bounded.cost) << what;
    EXPECT_GE(bounded.incumbent_cost, bounded.cost * (1 - kCostTol)) << what;
  }
  // The cases exercise what they are for: levels proven without a path, levels whose only
  // incumbent came from the feasibility pass, relaxed optima...
  EXPECT_GE(proofs, 3u);
  EXPECT_GE(paths, 1u);
  EXPECT_GE(relaxed, 3u);
  EXPECT_GE(compared, 4u);
  // ... and the dive's backtracking after a dead end, and the feasibility pass on the coarse
  // lattice giving the incumbent (d_max spans 10 steps of 0.2 m).
  EXPECT_GE(backtracks, 1u);
  EXPECT_GE(coarse_paths, 1u);
}

TEST(Preplanner, PreviousPlanIncumbentKeepsTheOptimum) {
  // Random dense worlds and target runs, each without a previous plan, with the exhaustive
  // optimum itself as the previous plan (the last layer not covered, as in the pipeline), and
  // with that plan randomly displaced: the bounded search's optimum is the exhaustive DP's.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::size_t compared = 0, dives = 0, wins = 0;
  for (unsigned seed = 21; seed <= 26; ++seed) {
    const V3 chaser(2.5 + 0.5 * u(rng), 2.5 + 0.5 * u(rng), 2.0);
    std::vector<V3> path;
    const V3 dir = V3(0.9 + 0.2 * u(rng), 0.5 + 0.3 * u(rng), 0).normalized();
    for (int k = 0; k <= 4; ++k) path.push_back(V3(4.0, 4.5, 1.0) + 0.9 * k * dir);
    const World w = denseWorld(seed, chaser, path);
    PreplanInput in = denseInput(w, chaser, path);
    CameraOptions camera;
    in.camera = &camera;
    PreplanOptions o;
    o.resolution = 0.2;
    o.search = PreplanOptions::Search::kExhaustive;
    const PreplanResult plain = preplan(in, o);
    if (!plain.usable()) continue;
    for (int variant = 0; variant < 3; ++variant) {
      in.previous.clear();
      if (variant > 0) {
        for (std::size_t k = 0; k + 1 < plain.viewpoints.size(); ++k) {
          const double s = variant == 1 ? 0.0 : 0.8;
          in.previous.push_back(plain.viewpoints[k] +
                                mrpt::math::TPoint3D{s * u(rng), s * u(rng), 0.3 * s * u(rng)});
        }
        in.previous.push_back(std::nullopt);
      }
      o.search = PreplanOptions::Search::kExhaustive;
      const PreplanResult exhaustive = preplan(in, o);
      o.search = PreplanOptions::Search::kBounded;
      const PreplanResult bounded = preplan(in, o);
      const std::string what = "seed " + std::to_string(seed) + " variant " +
                               std::to_string(variant) + ": " + bounded.statusString();
      ASSERT_EQ(bounded.status, exhaustive.status) << what;
      ASSERT_TRUE(bounded.usable()) << what;
      EXPECT_NEAR(bounded.cost, exhaustive.cost, kCostTol * exhaustive.cost) << what;
      EXPECT_GE(bounded.incumbent_cost, bounded.cost * (1 - kCostTol)) << what;
      if (variant == 0) {
        EXPECT_EQ(bounded.timings.previous_dives, 0u) << what;
      } else {
        EXPECT_GE(bounded.timings.previous_dives, 1u) << what;
      }
      dives += bounded.timings.previous_dives;
      wins += bounded.timings.previous_incumbents;
      ++compared;
    }
  }
  EXPECT_GE(compared, 12u);
  EXPECT_GE(dives, 8u);
  // The previous plan gave the incumbent at least once (else this test tests nothing new).
  EXPECT_GE(wins, 1u);
}

TEST(Preplanner, StencilsKeptBetweenPreplansGiveTheSameCosts) {
  // The edge stencils of one lattice step are kept from one preplan to the next (per thread);
  // a preplan with kept stencils, after another step, and on a fresh thread agree bit for bit.
  const World& w = streetWorld();
  PreplanInput in = streetInput(w);
  PreplanOptions o;
  o.resolution = 0.2;
  PreplanResult fresh;
  std::thread([&] { fresh = preplan(in, o); }).join();
  ASSERT_TRUE(fresh.usable()) << fresh.statusString();
  const PreplanResult first = preplan(in, o);
  const PreplanResult kept = preplan(in, o);
  PreplanOptions other = o;
  other.resolution = 0.25;
  ASSERT_TRUE(preplan(in, other).usable());
  const PreplanResult rebuilt = preplan(in, o);
  for (const PreplanResult* r : {&first, &kept, &rebuilt}) {
    EXPECT_EQ(r->cost, fresh.cost);
    ASSERT_EQ(r->edge_costs.size(), fresh.edge_costs.size());
    for (std::size_t k = 0; k < r->edge_costs.size(); ++k)
      EXPECT_EQ(r->edge_costs[k].visibility, fresh.edge_costs[k].visibility) << "edge " << k;
  }
}

TEST(Preplanner, LatticePsiKeptPerThreadIsResetForEveryPreplan) {
  // The lattice psi arrays of a thread are kept allocated between preplans, and only their
  // written entries are set back: a preplan after others with other aim points (the same
  // lattice indices, other psi), a larger lattice (the relaxed distance bounds) and another
  // step gives, bit for bit, what a fresh thread gives, with as many visibility() calls.
  const World& w = streetWorld();
  const PreplanInput in = streetInput(w);
  PreplanOptions o;
  o.resolution = 0.2;
  PreplanResult fresh;
  std::thread([&] { fresh = preplan(in, o); }).join();
  ASSERT_TRUE(fresh.usable()) << fresh.statusString();
  PreplanInput moved = in;
  for (auto& t : moved.targets) t.y -= 0.5;
  PreplanInput far = in;  // no candidate within d_max: solved at the relaxed distance
  far.chaser = {1.0, 1.0, 2.0};
  PreplanOptions coarse = o;
  coarse.resolution = 0.4;
  using Run = std::pair<const PreplanInput*, const PreplanOptions*>;
  for (const Run& run : {Run{&moved, &o}, Run{&far, &o}, Run{&in, &coarse}, Run{&far, &coarse}}) {
    ASSERT_TRUE(preplan(*run.first, *run.second).usable());
    const PreplanResult again = preplan(in, o);
    EXPECT_EQ(again.cost, fresh.cost);
    EXPECT_EQ(again.timings.psi_evaluations, fresh.timings.psi_evaluations);
    ASSERT_EQ(again.viewpoints.size(), fresh.viewpoints.size());
    for (std::size_t k = 0; k < again.viewpoints.size(); ++k) {
      EXPECT_EQ(again.viewpoints[k], fresh.viewpoints[k]) << "viewpoint " << k;
      EXPECT_EQ(again.viewpoint_visibility[k], fresh.viewpoint_visibility[k]) << "viewpoint " << k;
      EXPECT_EQ(again.edge_costs[k].visibility, fresh.edge_costs[k].visibility) << "edge " << k;
    }
  }
  // The relaxed case itself is reproduced after the others too.
  PreplanResult far_fresh;
  std::thread([&] { far_fresh = preplan(far, o); }).join();
  ASSERT_TRUE(far_fresh.usable());
  EXPECT_NE(far_fresh.status, PreplanStatus::kOptimal) << far_fresh.statusString();
  const PreplanResult far_again = preplan(far, o);
  EXPECT_EQ(far_again.cost, far_fresh.cost);
  EXPECT_EQ(far_again.timings.psi_evaluations, far_fresh.timings.psi_evaluations);
}

// ------------------------------------------------------------------ brute force
struct Reference {
  const PreplanInput& in;
  const PreplanOptions& o;
  std::vector<VisibilityField> fields;  // index 0: target start

  Reference(const PreplanInput& input, const PreplanOptions& opts) : in(input), o(opts) {
    const double h = o.resolution;
    const GridGeometry g =
        GridGeometry::covering({-0.5 * h, -0.5 * h, -0.5 * h}, {14.0, 14.0, 6.0}, h);
    std::vector<mrpt::math::TPoint3D> targets{*in.target_start};
    for (const auto& t : in.targets) targets.push_back(t);
    for (const auto& t : targets) fields.push_back(computeVisibilityField(*in.visibility, t, g));
  }
  double integral(int m, const V3& a, const V3& b) const {
    const double len = (b - a).norm();
    static const double x[3] = {0.5 - 0.5 * std::sqrt(0.6), 0.5, 0.5 + 0.5 * std::sqrt(0.6)};
    static const double wq[3] = {5.0 / 18, 8.0 / 18, 5.0 / 18};
    double I = 0;
    for (int s = 0; s < kRefSubintervals; ++s)
      for (int q = 0; q < 3; ++q) {
        const double u = (s + x[q]) / kRefSubintervals;
        I += wq[q] / kRefSubintervals * fields[m].interpolate(tp(a + u * (b - a)));
      }
    return len * I;
  }
  /// Eq. (5) edge cost from layer k-1 to k, or +inf when the edge is not admissible.
  double edgeCost(int k, const V3& a, const V3& b) const {
    const double len = (b - a).norm();
    if (len > o.d_max + kGeomTol) return INFINITY;
    if (segmentMinDistance(*in.collision, a, b) < o.r_safe) return INFINITY;
    const double I1 = integral(k - 1, a, b), I2 = integral(k, a, b);
    const double d = (b - e(in.targets[k - 1])).norm();
    double tracking = o.w_d * (d - o.d_des) * (d - o.d_des);
    if (o.cost == PreplanOptions::CostVariant::kFootage) {
      if (!framed(k, a, b)) return INFINITY;
      const V3 t0 = k == 1 ? e(*in.target_start) : e(in.targets[k - 2]);
      const V3 rel = (b - a) - (e(in.targets[k - 1]) - t0);
      // The gate: the share of the motion term left when b sees its aim point better than a
      // saw the one before.
      double gate = 1.0;
      if (o.motion_gate > 0) {
        const double gain = visibility(*in.visibility, tp(b), in.targets[k - 1]) -
                            visibility(*in.visibility, tp(a), tp(t0));
        gate = std::clamp(1.0 - gain / o.motion_gate, 0.0, 1.0);
      }
      // |rel x u|, u along the sight line, or |rel|; squared unless motion_norm = length.
      const double size =
          o.motion == PreplanOptions::MotionTerm::kLateral
              ? rel.cross(((a + b) - (e(in.targets[k - 1]) + t0)).normalized()).norm()
              : rel.norm();
      tracking += gate * o.w_m * o.w_v *
                  (o.motion_norm == PreplanOptions::MotionNorm::kLength ? size : size * size);
      // The travel term: the chaser's step beyond (1 + slack) times the target's (travel_turn
      // = 0 here, so it is in every edge).
      tracking += o.w_travel *
                  std::max(0.0, len - (1 + o.travel_slack) * (e(in.targets[k - 1]) - t0).norm());
      if (!in.recovering && k - 1 < static_cast<int>(in.previous.size()) && in.previous[k - 1])
        tracking += o.w_c * (b - e(*in.previous[k - 1])).squaredNorm();
      if (in.recovering) {
        // Depression of the aim point beyond the (fixed) optical axis' desired depression.
        const V3 r = b - e(in.targets[k - 1]);
        const double dep = std::asin(r.z() / r.norm());
        const double want = in.camera->pitch_down + in.camera->desiredDown();
        tracking += o.w_recovery * (dep - want) * (dep - want);
      }
    }
    const bool reference = o.cost == PreplanOptions::CostVariant::kReferenceCode;
    if (!reference && !(o.cost == PreplanOptions::CostVariant::kFootage &&
                        o.visibility_term == PreplanOptions::VisibilityTerm::kMean)) {
      if (!(I1 > 0 && I2 > 0)) return INFINITY;
      return len * len + o.w_v / std::sqrt(I1 * I2) + tracking;
    }
    // A zero-length edge (hover on a lattice point) has the point's psi as its mean.
    const double m1 = len > 0 ? I1 / len : fields[k - 1].interpolate(tp(a));
    const double m2 = len > 0 ? I2 / len : fields[k].interpolate(tp(a));
    if (!(m1 > 0 && m2 > 0)) return INFINITY;
    if (reference) return len + o.w_v / std::sqrt(m1 * m2) + tracking;
    return len * len + o.w_v / (o.visibility_length * std::sqrt(m1 * m2)) + tracking;
  }
  /// Footage framing rule: at s = i/8 (i = 1..7) of the edge, chaser and aim point moving
  /// linearly, the aim point is at least d_l away and its depression inside the camera window.
  bool framed(int k, const V3& a, const V3& b) const {
    const V3 t0 = k == 1 ? e(*in.target_start) : e(in.targets[k - 2]);
    const V3 t1 = e(in.targets[k - 1]);
    const double half = 0.5 * in.camera->vfov - in.camera->margin;
    for (int i = 1; i < 8; ++i) {
      const double s = i / 8.0;
      const V3 r = (a + s * (b - a)) - (t0 + s * (t1 - t0));
      const double dep = std::asin(r.z() / r.norm());
      if (r.norm() < o.d_l || std::abs(dep - in.camera->pitch_down) > half) return false;
    }
    return true;
  }
  /// Candidate set V_k by direct enumeration of the lattice.
  std::vector<V3> candidates(int k) const {
    std::vector<V3> out;
    const V3 t = e(in.targets[k - 1]);
    const double h = o.resolution;
    for (int i = -100; i <= 100; ++i)
      for (int j = -100; j <= 100; ++j)
        for (int l = -100; l <= 100; ++l) {
          const V3 p = h * V3(i, j, l);
          const double d = (p - t).norm();
          if (d < o.d_l || d > o.d_u) continue;
          const double el = std::asin((p.z() - t.z()) / d);
          if (el < o.elevation_min || el > o.elevation_max) continue;
          if (o.cost == PreplanOptions::CostVariant::kFootage &&
              std::abs(el - in.camera->pitch_down) > 0.5 * in.camera->vfov - in.camera->margin)
            continue;
          if (!in.collision->contains(tp(p)) || p.z() < o.min_altitude || p.z() > o.max_altitude)
            continue;
          if (in.collision->distance(tp(p)) < o.r_safe) continue;
          if (!(visibility(*in.visibility, tp(p), tp(t)) > o.visibility_threshold)) continue;
          out.push_back(p);
        }
    return out;
  }
};

bool lessV(const V3& a, const V3& b) {
  return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
}

/// Cost variant, for footage whether the chaser is recovering the framing, the motion term, its
/// gate [m], the visibility term and the motion term's norm.
using BruteForceCase =
    std::tuple<PreplanOptions::CostVariant, bool, PreplanOptions::MotionTerm, double,
               PreplanOptions::VisibilityTerm, PreplanOptions::MotionNorm>;
class BruteForce : public ::testing::TestWithParam<BruteForceCase> {};

TEST_P(BruteForce, OptimumEqualsEnumerationOfAllPaths) {
  const World& w = streetWorld();
  PreplanInput in = streetInput(w);
  in.targets.resize(3);
  in.chaser = {4.0, 5.6, 2.0};
  PreplanOptions o;
  o.cost = std::get<0>(GetParam());
  o.motion = std::get<2>(GetParam());
  o.motion_gate = std::get<3>(GetParam());
  o.visibility_term = std::get<4>(GetParam());
  o.motion_norm = std::get<5>(GetParam());
  o.visibility_length = 0.7;  // footage, mean: c_v scaled by 1 / 0.7
  CameraOptions camera;
  camera.pitch_down = 25.0 * M_PI / 180;  // window 0..50 deg with the 5 deg margin
  if (o.cost == PreplanOptions::CostVariant::kFootage) {
    // A previous plan beside the targets pulls the optimum off the pure eq. (5) one.
    in.camera = &camera;
    in.recovering = std::get<1>(GetParam());
    for (const auto& t : in.targets) in.previous.push_back(t + mrpt::math::TPoint3D{0.3, 1.4, 1.0});
  }
  o.resolution = 0.5;
  o.d_l = 1.0;
  o.d_u = 2.0;
  o.d_des = 1.5;
  o.d_max = 1.5;
  o.w_v = 2.0;
  o.w_m = 1.5;  // footage: the motion term is in every edge
  // footage: the travel term in every edge too (not with the gate, whose test counts the edges
  // it frees of the motion terms).
  o.w_travel = o.motion_gate > 0 ? 0.0 : 0.8;
  o.travel_slack = 0.2;
  o.travel_turn = 0.0;
  o.prune_by_bounds = false;
  const PreplanResult full = preplan(in, o);
  ASSERT_EQ(full.status, PreplanStatus::kOptimal) << full.statusString();
  const Reference ref(in, o);

  // The candidate sets.
  std::vector<std::vector<V3>> layers(4);
  layers[0] = {e(in.chaser)};
  for (int k = 1; k <= 3; ++k) {
    layers[k] = ref.candidates(k);
    std::vector<V3> got;
    for (const auto& n : full.nodes)
      if (n.layer == k) got.push_back(e(n.position));
    std::sort(layers[k].begin(), layers[k].end(), lessV);
    std::sort(got.begin(), got.end(), lessV);
    ASSERT_EQ(got.size(), layers[k].size()) << "layer " << k;
    for (std::size_t i = 0; i < got.size(); ++i)
      ASSERT_LT((got[i] - layers[k][i]).norm(), kGeomTol);
  }
  // Every admissible pair, with its reference cost.
  std::vector<std::map<std::pair<int, int>, double>> cost(4);
  std::size_t admissible = 0;
  for (int k = 1; k <= 3; ++k)
    for (int i = 0; i < static_cast<int>(layers[k - 1].size()); ++i)
      for (int j = 0; j < static_cast<int>(layers[k].size()); ++j) {
        const double c = ref.edgeCost(k, layers[k - 1][i], layers[k][j]);
        if (std::isfinite(c)) cost[k][{i, j}] = c, ++admissible;
      }
  ASSERT_GT(admissible, 500u);
  // Enumerate every path v_0 -> V_1 -> V_2 -> V_3.
  double best = INFINITY;
  std::size_t paths = 0;
  std::function<void(int, int, double)> dfs = [&](int k, int i, double acc) {
    if (k == 3) {
      ++paths;
      best = std::min(best, acc);
      return;
    }
    for (int j = 0; j < static_cast<int>(layers[k + 1].size()); ++j) {
      const auto it = cost[k + 1].find({i, j});
      if (it != cost[k + 1].end()) dfs(k + 1, j, acc + it->second);
    }
  };
  dfs(0, 0, 0.0);
  ASSERT_GT(paths, 1000u);
  EXPECT_NEAR(full.cost, best, kRefTol * best);
  // The graph's edge costs agree with the reference, edge by edge.
  std::size_t checked = 0;
  for (const auto& [ids, edge] : full.graph.edges) {
    const int k = full.nodes[ids.second].layer;
    const double c =
        ref.edgeCost(k, e(full.nodes[ids.first].position), e(full.nodes[ids.second].position));
    ASSERT_NEAR(edge.cost, c, kRefTol * c) << "edge " << ids.first << "->" << ids.second;
    ++checked;
  }
  EXPECT_EQ(checked, full.totalEdges());
  if (o.motion_gate > 0) {
    // The gate frees some edges of the motion term and leaves it on others.
    std::size_t free = 0, charged = 0;
    for (const auto& [ids, edge] : full.graph.edges) ++(edge.motion == 0 ? free : charged);
    EXPECT_GT(free, 0u);
    EXPECT_GT(charged, 0u);
  }
  if (in.camera) {
    // The framing rule rejected edges between admissible candidates, and the footage terms
    // are in the optimum.
    std::size_t framing = 0;
    for (const auto& l : full.layers) framing += l.rejected_edge_framing;
    EXPECT_GT(framing, 0u);
    EXPECT_GT(in.recovering ? full.terms.framing : full.terms.consistency, 0.0);
    EXPECT_EQ(in.recovering ? full.terms.consistency : full.terms.framing, 0.0);
    EXPECT_GT(full.terms.motion, 0.0);
  }
  // The pruned searches find the same optimum.
  o.prune_by_bounds = true;
  for (const auto search : kSearches) {
    o.search = search;
    const PreplanResult pruned = preplan(in, o);
    EXPECT_NEAR(pruned.cost, full.cost, kCostTol * full.cost)
        << toString(search) << " " << pruned.statusString();
  }
}

constexpr auto kPaper = PreplanOptions::CostVariant::kPaper;
constexpr auto kReferenceCode = PreplanOptions::CostVariant::kReferenceCode;
constexpr auto kFootage = PreplanOptions::CostVariant::kFootage;
constexpr auto kRelative = PreplanOptions::MotionTerm::kRelative;
constexpr auto kLateral = PreplanOptions::MotionTerm::kLateral;
constexpr auto kIntegral = PreplanOptions::VisibilityTerm::kIntegral;
constexpr auto kMean = PreplanOptions::VisibilityTerm::kMean;
constexpr auto kSquared = PreplanOptions::MotionNorm::kSquared;
constexpr auto kLength = PreplanOptions::MotionNorm::kLength;
INSTANTIATE_TEST_SUITE_P(
    Variants, BruteForce,
    ::testing::Values(BruteForceCase{kPaper, false, kRelative, 0.0, kIntegral, kSquared},
                      BruteForceCase{kReferenceCode, false, kRelative, 0.0, kIntegral, kSquared},
                      BruteForceCase{kFootage, false, kRelative, 0.0, kIntegral, kSquared},
                      BruteForceCase{kFootage, true, kRelative, 0.0, kIntegral, kSquared},
                      BruteForceCase{kFootage, false, kLateral, 0.0, kIntegral, kSquared},
                      BruteForceCase{kFootage, false, kLateral, 0.3, kIntegral, kSquared},
                      BruteForceCase{kFootage, false, kRelative, 0.0, kMean, kSquared},
                      BruteForceCase{kFootage, true, kLateral, 0.3, kMean, kSquared},
                      BruteForceCase{kFootage, false, kLateral, 0.0, kMean, kLength},
                      BruteForceCase{kFootage, true, kRelative, 0.3, kMean, kLength}));

TEST(Preplanner, ReferenceVariantChangesTheCostAsSpecified) {
  const World& w = streetWorld();
  const PreplanInput in = streetInput(w);
  PreplanOptions o;
  o.prune_by_bounds = false;
  const PreplanResult paper = preplan(in, o);
  o.cost = PreplanOptions::CostVariant::kReferenceCode;
  const PreplanResult refc = preplan(in, o);
  ASSERT_EQ(paper.status, PreplanStatus::kOptimal);
  ASSERT_EQ(refc.status, PreplanStatus::kOptimal);
  ASSERT_EQ(paper.nodes.size(), refc.nodes.size());
  std::size_t common = 0;
  for (const auto& [ids, pe] : paper.graph.edges) {
    const auto range = refc.graph.getEdges(ids.first, ids.second);
    ASSERT_NE(range.first, range.second);
    const PreplanEdge& re = range.first->second;
    const double len =
        (e(paper.nodes[ids.first].position) - e(paper.nodes[ids.second].position)).norm();
    // Unsquared step length; mean psi = integral / length, so c_v(reference) = length * c_v(paper).
    EXPECT_NEAR(re.interval, len, kGeomTol);
    EXPECT_NEAR(pe.interval, len * len, kGeomTol);
    EXPECT_NEAR(re.visibility, len * pe.visibility, 1e-9 * std::max(1.0, re.visibility));
    EXPECT_EQ(re.tracking, pe.tracking);
    ++common;
  }
  EXPECT_GT(common, 1000u);
  // Zero-length edges (same lattice point in consecutive layers) exist only in the reference
  // variant.
  EXPECT_GT(refc.graph.edgeCount(), paper.graph.edgeCount());
}

// ------------------------------------------------------------------ w_v
// Target walking past a row of pillars: the shortest chase keeps close behind them, the
// visible one stays in the open.
const World& pillarWorld() {
  static const World w = testing_worlds::makeWorld(
      V3(0, 0, 0), V3(14, 14, 6), 0.1,
      {Block{V3(4.0, 5.3, 0), V3(4.3, 5.6, 3.0)}, Block{V3(5.5, 5.3, 0), V3(5.8, 5.6, 3.0)},
       Block{V3(7.0, 5.3, 0), V3(7.3, 5.6, 3.0)}, Block{V3(8.5, 5.3, 0), V3(8.8, 5.6, 3.0)},
       Block{V3(3.0, 8.4, 0), V3(10, 8.8, 2.2)}});
  return w;
}

TEST(Preplanner, LargerVisibilityWeightNeverWorsensVisibilityCost) {
  const World& w = pillarWorld();
  PreplanInput in;
  in.chaser = {3.5, 4.8, 1.6};
  in.target_start = mrpt::math::TPoint3D{3.5, 7.0, 0.8};
  for (int k = 1; k <= 4; ++k) in.targets.push_back({3.5 + 1.1 * k, 7.0, 0.8});
  in.collision = &w.collision;
  in.visibility = &w.visibility;
  double prev_cv = INFINITY;
  double psi_low = 0, psi_high = 0, cv_low = 0, cv_high = 0;
  const std::vector<double> weights{0.1, 0.3, 1.0, 3.0, 10.0, 30.0};
  for (double w_v : weights) {
    PreplanOptions o;
    o.w_v = w_v;
    const PreplanResult r = preplan(in, o);
    ASSERT_EQ(r.status, PreplanStatus::kOptimal) << r.statusString();
    const double cv = r.terms.visibility / w_v;  // sum of c_v along sigma
    // Exchange argument: for exact optima, sum c_v is non-increasing in w_v.
    EXPECT_LE(cv, prev_cv * (1 + 1e-12)) << "w_v=" << w_v;
    prev_cv = cv;
    double psi_sum = 0;
    for (std::size_t k = 0; k < r.viewpoints.size(); ++k)
      psi_sum += visibility(w.visibility, r.viewpoints[k], in.targets[k]);
    if (w_v == weights.front()) psi_low = psi_sum, cv_low = cv;
    if (w_v == weights.back()) psi_high = psi_sum, cv_high = cv;
  }
  EXPECT_LT(cv_high, cv_low);
  EXPECT_GT(psi_high, psi_low);
}

/// Metres the viewpoints fly beyond (1 + slack) times the target's steps, edge by edge.
double travelExcess(const PreplanInput& in, const PreplanResult& r, double slack) {
  double excess = 0;
  V3 a = e(in.chaser), t = e(*in.target_start);
  for (std::size_t k = 0; k < r.viewpoints.size(); ++k) {
    const V3 b = e(r.viewpoints[k]), u = e(in.targets[k]);
    excess += std::max(0.0, (b - a).norm() - (1 + slack) * (u - t).norm());
    a = b, t = u;
  }
  return excess;
}

TEST(Preplanner, TravelTermShortensTheFlightRoundATurnAndActsOnlyOnATurn) {
  // The target walks 0.5 m per layer along +x, then turns 80 deg to its right; the chaser is
  // 2.1 m behind it and to its left, on the outside of the turn.
  const World& w = streetWorld();
  PreplanInput in;
  in.chaser = {1.6, 7.6, 2.0};
  in.target_start = mrpt::math::TPoint3D{3.5, 7.0, 1.0};
  const double a = -80.0 * M_PI / 180;
  in.targets = {{4.0, 7.0, 1.0},
                {4.5, 7.0, 1.0},
                {4.5 + 0.5 * std::cos(a), 7.0 + 0.5 * std::sin(a), 1.0},
                {4.5 + std::cos(a), 7.0 + std::sin(a), 1.0}};
  in.collision = &w.collision;
  in.visibility = &w.visibility;
  PreplanOptions o;
  o.d_des = 2.0;
  o.travel_slack = 0.1;
  o.travel_turn = 30.0 * M_PI / 180;
  // Exchange argument: for exact optima the charged excess is non-increasing in w_travel.
  double prev = INFINITY, first = 0, last = 0;
  const std::vector<double> weights{0.0, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0};
  for (double w_t : weights) {
    o.w_travel = w_t;
    const PreplanResult r = preplan(in, o);
    ASSERT_EQ(r.status, PreplanStatus::kOptimal) << r.statusString();
    expectViewpointProperties(in, o, r, o.d_l, o.d_u);
    const double excess = travelExcess(in, r, o.travel_slack);
    EXPECT_NEAR(r.terms.motion, w_t * excess, 1e-9 * std::max(1.0, r.cost)) << "w=" << w_t;
    EXPECT_LE(excess, prev + 1e-12) << "w_travel=" << w_t;
    prev = excess;
    if (w_t == weights.front()) first = excess;
    if (w_t == weights.back()) last = excess;
  }
  EXPECT_GT(first, 0.3) << "the plan without the term should swing round the turn";
  EXPECT_LT(last, 0.5 * first);
  // The gate: the forecast turns by 80 deg, so a gate at 90 deg leaves the plan as without the
  // term; an observed past step at 143 deg to the last forecast step opens it.
  o.w_travel = 0.0;
  const PreplanResult off = preplan(in, o);
  o.w_travel = 16.0;
  o.travel_turn = 90.0 * M_PI / 180;
  const PreplanResult gated = preplan(in, o);
  ASSERT_EQ(gated.viewpoints.size(), off.viewpoints.size());
  for (std::size_t k = 0; k < off.viewpoints.size(); ++k)
    EXPECT_EQ(gated.viewpoints[k], off.viewpoints[k]) << "viewpoint " << k;
  EXPECT_EQ(gated.terms.motion, 0.0);
  in.target_past = mrpt::math::TPoint3D{3.0, 6.0, 1.0};
  const PreplanResult turned = preplan(in, o);
  ASSERT_EQ(turned.status, PreplanStatus::kOptimal) << turned.statusString();
  EXPECT_LT(travelExcess(in, turned, o.travel_slack), 0.5 * first);
}

// ------------------------------------------------------------------ corridors
TEST(Preplanner, CorridorBoxesAreObstacleFreeInDenseWorlds) {
  int usable = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const V3 chaser(3.0, 3.0, 2.0);
    std::vector<V3> path;
    for (int k = 0; k <= 4; ++k) path.push_back(V3(4.0 + 0.9 * k, 5.0 + 0.4 * k, 1.0));
    const World w = denseWorld(seed, chaser, path);
    const PreplanInput in = denseInput(w, chaser, path);
    PreplanOptions o;
    const PreplanResult r = preplan(in, o);
    if (!r.usable()) continue;
    ++usable;
    expectViewpointProperties(in, o, r,
                              r.status == PreplanStatus::kRelaxedDistance ? o.relaxed_d_l : o.d_l,
                              r.status == PreplanStatus::kRelaxedDistance ? o.relaxed_d_u : o.d_u);
    ASSERT_EQ(r.corridors.size(), 4u);
    V3 prev = chaser;
    for (std::size_t k = 0; k < r.corridors.size(); ++k) {
      const OrientedBox& box = r.corridors[k];
      ASSERT_TRUE(r.corridor_certified[k]) << "seed " << seed << " box " << k;
      EXPECT_LE(box.half_extents.y(), o.r_c + kGeomTol);
      EXPECT_TRUE(box.contains(prev, kGeomTol));
      EXPECT_TRUE(box.contains(e(r.viewpoints[k]), kGeomTol));
      constexpr int kS = 16;
      for (int i = 0; i <= kS; ++i)
        for (int j = 0; j <= kS; ++j)
          for (int l = 0; l <= kS; ++l) {
            const V3 loc = (V3(i, j, l) * (2.0 / kS) - V3::Ones()).cwiseProduct(box.half_extents);
            const V3 x = box.fromLocal(loc);
            ASSERT_GE(w.collision.distance(tp(x)), o.corridor_margin)
                << "seed " << seed << " box " << k;
            ASSERT_NE(w.collision_grid.cellAt(tp(x), OccupancyGrid::kFree),
                      OccupancyGrid::kOccupied);
            // A_k x <= b_k describes the same box.
            const Eigen::Matrix<double, 6, 1> s = r.A[k] * x - r.b[k];
            ASSERT_LE(s.maxCoeff(), kGeomTol);
          }
      prev = e(r.viewpoints[k]);
    }
  }
  EXPECT_GE(usable, 4);
}

// ------------------------------------------------------------------ infeasible cases
TEST(Preplanner, ChaserTooCloseToAnObstacleHolds) {
  const World& w = streetWorld();
  PreplanInput in = streetInput(w);
  in.chaser = {3.5, 8.35, 1.0};  // 0.15 m from building A
  ASSERT_LT(w.collision.distance(in.chaser), 0.3);
  const PreplanResult r = preplan(in, PreplanOptions{});
  EXPECT_EQ(r.status, PreplanStatus::kHoldUnsafeStart);
  EXPECT_FALSE(r.usable());
  ASSERT_EQ(r.viewpoints.size(), in.targets.size());
  for (const auto& v : r.viewpoints) EXPECT_EQ(e(v), e(in.chaser));
}

TEST(Preplanner, OccludedTargetRelaxesVisibilityFirst) {
  // The target stands inside a closed hollow room: nothing outside sees it.
  std::vector<Block> walls{Block{V3(5, 5, 0), V3(9, 5.3, 3)}, Block{V3(5, 8.7, 0), V3(9, 9, 3)},
                           Block{V3(5, 5, 0), V3(5.3, 9, 3)}, Block{V3(8.7, 5, 0), V3(9, 9, 3)},
                           Block{V3(5, 5, 2.7), V3(9, 9, 3)}};
  const World w = testing_worlds::makeWorld(V3(0, 0, 0), V3(14, 14, 6), 0.1, walls);
  PreplanInput in;
  in.chaser = {3.0, 7.0, 2.0};
  in.target_start = mrpt::math::TPoint3D{6.0, 7.0, 1.0};
  for (int k = 1; k <= 4; ++k) in.targets.push_back({6.0, 7.0, 1.0});
  in.collision = &w.collision;
  in.visibility = &w.visibility;
  PreplanOptions o;
  o.d_u = 4.0;
  const PreplanResult r = preplan(in, o);
  EXPECT_EQ(r.status, PreplanStatus::kRelaxedVisibility) << r.statusString();
  EXPECT_TRUE(r.usable());
  // Candidates inside the room see the target but cannot be reached from outside.
  EXPECT_NE(r.message.find("optimal: no path"), std::string::npos) << r.message;
  expectViewpointProperties(in, o, r, o.d_l, o.d_u);
  // The dive finds no path on the nominal level; the feasibility pass proves that none exists
  // without a costed search, and the relaxed optimum is the exhaustive DP's.
  EXPECT_EQ(r.timings.feasibility_proofs, 1u) << r.message;
  EXPECT_NE(r.message.find("is unreachable"), std::string::npos) << r.message;
  o.search = PreplanOptions::Search::kExhaustive;
  const PreplanResult exhaustive = preplan(in, o);
  ASSERT_EQ(exhaustive.status, r.status) << exhaustive.statusString();
  EXPECT_NEAR(r.cost, exhaustive.cost, kCostTol * exhaustive.cost);
}

/// A thick solid shell fills every point between 0.7 m and 1.8 m around the target (except the
/// target's pocket), so no candidate exists in [1.0, 1.5] even without visibility.
World blockedShellWorld() {
  std::vector<Block> blocks{Block{V3(5.2, 5.2, 0), V3(8.8, 8.8, 2.8)}};
  World w = testing_worlds::makeWorld(V3(0, 0, 0), V3(14, 14, 6), 0.1, blocks);
  // Hollow pocket around the target.
  {
    const GridGeometry& g = w.collision_grid.geometry();
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const auto c = g.cellCenter(i, j, k);
          if (std::abs(c.x - 7) < 0.5 && std::abs(c.y - 7) < 0.5 && c.z > 0.1 && c.z < 1.5) {
            w.collision_grid.setCell(i, j, k, OccupancyGrid::kFree);
            w.visibility_grid.setCell(i, j, k, OccupancyGrid::kFree);
          }
        }
    EsdfOptions eo;
    eo.max_distance = 10.0;
    w.collision = Esdf::compute(w.collision_grid, eo);
    w.visibility = Esdf::compute(w.visibility_grid, eo);
  }
  return w;
}

/// The target in the pocket at every layer, or (`walking_in`) outside the shell at the first
/// three layers and in the pocket only at the last.
PreplanInput blockedShellInput(const World& w, bool walking_in = false) {
  PreplanInput in;
  in.chaser = {3.0, 7.0, 3.0};
  in.target_start = mrpt::math::TPoint3D{walking_in ? 3.5 : 7.0, 7.0, 1.0};
  for (int k = 1; k <= 4; ++k)
    in.targets.push_back({walking_in && k < 4 ? 3.5 + 0.5 * k : 7.0, 7.0, 1.0});
  in.collision = &w.collision;
  in.visibility = &w.visibility;
  return in;
}

PreplanOptions blockedShellOptions() {
  PreplanOptions o;
  o.d_l = 1.0;
  o.d_des = 1.2;
  o.d_u = 1.5;
  return o;
}

TEST(Preplanner, BlockedShellRelaxesTheDistanceBounds) {
  const World w = blockedShellWorld();
  const PreplanInput in = blockedShellInput(w);
  const PreplanOptions o = blockedShellOptions();
  const PreplanResult r = preplan(in, o);
  EXPECT_EQ(r.status, PreplanStatus::kRelaxedDistance) << r.statusString();
  EXPECT_TRUE(r.usable());
  expectViewpointProperties(in, o, r, o.relaxed_d_l, o.relaxed_d_u);
}

TEST(Preplanner, UnreachableTargetHoldsWithoutPath) {
  const World& w = streetWorld();
  PreplanInput in = streetInput(w);
  in.chaser = {12.5, 1.0, 4.0};  // farther than N * d_max + d_u from every target point
  const PreplanResult r = preplan(in, PreplanOptions{});
  EXPECT_EQ(r.status, PreplanStatus::kHoldNoPath) << r.statusString();
  EXPECT_FALSE(r.usable());
  ASSERT_EQ(r.viewpoints.size(), 4u);
  EXPECT_EQ(e(r.viewpoints.back()), e(in.chaser));
  ASSERT_EQ(r.corridors.size(), 4u);
  EXPECT_TRUE(r.corridor_certified[0]);
}

TEST(Preplanner, BadInputIsAStatusNotAnException) {
  const World& w = streetWorld();
  PreplanInput in = streetInput(w);
  in.targets[2].y = std::nan("");
  EXPECT_EQ(preplan(in, PreplanOptions{}).status, PreplanStatus::kInvalidInput);
  in = streetInput(w);
  in.targets.clear();
  EXPECT_EQ(preplan(in, PreplanOptions{}).status, PreplanStatus::kInvalidInput);
  in = streetInput(w);
  in.chaser = {-5, 0, 1};
  EXPECT_EQ(preplan(in, PreplanOptions{}).status, PreplanStatus::kInvalidInput);
}

TEST(Preplanner, InvalidOptionsAndMissingFieldsThrow) {
  const World& w = streetWorld();
  PreplanOptions bad;
  bad.r_c = 0.4;
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { preplan(streetInput(w), bad); },
                                                  {"[preplanner] r_c = 0.4"}));
  PreplanInput in = streetInput(w);
  in.collision = nullptr;
  EXPECT_THROW(preplan(in, PreplanOptions{}), std::invalid_argument);
}

TEST(Preplanner, ExactPsiQuadratureAlsoMeetsEveryConstraint) {
  const World& w = streetWorld();
  const PreplanInput in = streetInput(w);
  PreplanOptions o;
  o.psi_integration = PreplanOptions::PsiIntegration::kExact;
  o.quadrature_points = 4;
  const PreplanResult r = preplan(in, o);
  ASSERT_EQ(r.status, PreplanStatus::kOptimal) << r.statusString();
  expectViewpointProperties(in, o, r, o.d_l, o.d_u);
  PreplanInput two = in;
  two.targets.resize(2);
  const PreplanResult pruned2 = preplan(two, o);
  o.prune_by_bounds = false;
  EXPECT_NEAR(preplan(two, o).cost, pruned2.cost, kCostTol * pruned2.cost);
}

// ------------------------------------------------------------------ budgets
constexpr double kWorkOverrun = 1.1;  // [-] a work budget may be passed by one node's scan at most
constexpr double kWallTolerance = 1.5;  // [-] wall-clock overrun allowed on a loaded test machine
constexpr int kWallTries = 5;           // best of this many runs (scheduling noise)

/// The street with a camera and a previous plan (cost = footage), or without (other costs).
PreplanInput budgetInput(const World& w, PreplanOptions::CostVariant variant,
                         const CameraOptions& camera) {
  PreplanInput in = streetInput(w);
  if (variant == PreplanOptions::CostVariant::kFootage) {
    in.camera = &camera;
    for (const auto& t : in.targets)
      in.previous.push_back(t + mrpt::math::TPoint3D{-1.5, 0.5, 1.2});
  }
  return in;
}

TEST(Preplanner, WorkBudgetGivesAFeasiblePathWithAProvenGap) {
  const World& w = streetWorld();
  CameraOptions camera;
  camera.pitch_down = 25.0 * M_PI / 180;
  for (const auto variant :
       {PreplanOptions::CostVariant::kPaper, PreplanOptions::CostVariant::kReferenceCode,
        PreplanOptions::CostVariant::kFootage}) {
    const PreplanInput in = budgetInput(w, variant, camera);
    PreplanOptions o;
    o.cost = variant;
    o.resolution = 0.2;
    const PreplanResult exact = preplan(in, o);
    ASSERT_TRUE(exact.usable()) << exact.statusString();
    ASSERT_FALSE(exact.budget_limited);
    const std::size_t full_work = exact.timings.work;
    ASSERT_GT(full_work, 5000u) << "the problem is too small to test a budget";
    int limited = 0;
    for (double share : {0.1, 0.3, 0.6}) {
      o.work_budget = static_cast<int>(share * full_work);
      const PreplanResult r = preplan(in, o);
      const std::string what = std::string(toString(variant)) + " budget " +
                               std::to_string(o.work_budget) + " of " + std::to_string(full_work);
      if (!r.usable()) {
        // Only when the dive itself did not fit the budget.
        EXPECT_EQ(r.status, PreplanStatus::kHoldNoPath) << what;
        EXPECT_NE(r.message.find("budget"), std::string::npos) << r.message;
        continue;
      }
      EXPECT_LE(r.timings.work, kWorkOverrun * o.work_budget) << what;
      if (r.status != exact.status) {
        // A stricter level was left undecided by its share of the budget: a relaxed plan.
        EXPECT_TRUE(r.budget_limited) << what;
        EXPECT_GT(static_cast<int>(r.status), static_cast<int>(exact.status)) << what;
        EXPECT_NE(r.message.find("the budget ran out"), std::string::npos) << r.message;
        continue;
      }
      if (!r.budget_limited) {
        EXPECT_NEAR(r.cost, exact.cost, kCostTol * exact.cost) << what;
        continue;
      }
      ++limited;
      // A feasible path of the same problem, and a lower bound that holds.
      EXPECT_GE(r.cost, exact.cost * (1 - kCostTol)) << what;
      EXPECT_LE(r.lower_bound, exact.cost * (1 + kCostTol)) << what;
      EXPECT_NEAR(r.gap(), r.cost - r.lower_bound, kCostTol * r.cost) << what;
      EXPECT_NE(r.message.find("budget"), std::string::npos) << r.message;
      expectViewpointProperties(in, o, r, o.d_l, o.d_u);
      EXPECT_NEAR(r.cost, r.terms.total(), kCostTol * r.cost) << what;
      // Deterministic: the same budget gives the same plan and bound.
      const PreplanResult again = preplan(in, o);
      EXPECT_EQ(again.cost, r.cost) << what;
      EXPECT_EQ(again.lower_bound, r.lower_bound) << what;
    }
    EXPECT_GE(limited, 1) << toString(variant) << ": no budget stopped the search";
    // A budget above the work needed changes nothing.
    o.work_budget = static_cast<int>(2 * full_work);
    const PreplanResult r = preplan(in, o);
    EXPECT_FALSE(r.budget_limited);
    EXPECT_NEAR(r.cost, exact.cost, kCostTol * exact.cost);
  }
}

/// The reason given for constraint level `level` in a preplan's message ("" when none).
std::string levelReason(const std::string& message, PreplanStatus level) {
  const std::string key = std::string(toString(level)) + ": ";
  const std::size_t at = message.find(key);
  if (at == std::string::npos) return "";
  const std::size_t end = message.find_first_of(";)", at);
  return message.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

TEST(Preplanner, BudgetCutLevelIsNeverReportedWithoutAPath) {
  // The stricter levels have candidates at the first three layers and none at the last: their
  // proofs scan three layers. A budget that cuts a scan short must say so, never report the
  // level proven without a path, and a path found must keep the exact optimum's bounds.
  const World w = blockedShellWorld();
  const PreplanInput in = blockedShellInput(w, true);
  PreplanOptions o = blockedShellOptions();
  o.resolution = 0.2;
  const PreplanResult exact = preplan(in, o);
  ASSERT_EQ(exact.status, PreplanStatus::kRelaxedDistance) << exact.statusString();
  ASSERT_FALSE(exact.budget_limited);
  const std::size_t full_work = exact.timings.work;
  ASSERT_GT(full_work, 5000u) << "the problem is too small to test a budget";
  int cut = 0, usable = 0;
  for (double share : {0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.2, 0.3}) {
    o.work_budget = static_cast<int>(share * full_work);
    const std::string what =
        "budget " + std::to_string(o.work_budget) + " of " + std::to_string(full_work);
    const PreplanResult r = preplan(in, o);
    EXPECT_LE(r.timings.work, kWorkOverrun * o.work_budget) << what;
    for (const auto level : {PreplanStatus::kOptimal, PreplanStatus::kRelaxedVisibility}) {
      const std::string reason = levelReason(r.message, level);
      if (reason.empty()) continue;
      if (reason.find("the budget ran out") != std::string::npos) {
        ++cut;
        continue;
      }
      EXPECT_EQ(reason, levelReason(exact.message, level)) << what << ": " << r.message;
    }
    if (!r.usable()) {
      EXPECT_EQ(r.status, PreplanStatus::kHoldNoPath) << what;
      EXPECT_NE(r.message.find("the budget ran out"), std::string::npos) << r.message;
      continue;
    }
    ++usable;
    EXPECT_EQ(r.status, PreplanStatus::kRelaxedDistance) << what << ": " << r.statusString();
    EXPECT_GE(r.cost, exact.cost * (1 - kCostTol)) << what;
    EXPECT_LE(r.lower_bound, exact.cost * (1 + kCostTol)) << what;
    EXPECT_NEAR(r.cost, r.terms.total(), kCostTol * r.cost) << what;
    expectViewpointProperties(in, o, r, o.relaxed_d_l, o.relaxed_d_u);
  }
  EXPECT_GE(cut, 1) << "no budget cut a stricter level's proof";
  EXPECT_GE(usable, 1) << "no budget left a path";
}

TEST(Preplanner, WallClockBudgetIsKeptOnALargeLattice) {
  const World& w = streetWorld();
  const PreplanInput in = streetInput(w);
  PreplanOptions o;
  o.cost = PreplanOptions::CostVariant::kPaper;
  o.resolution = 0.1;
  o.relaxed_d_u = 5.0;  // a smaller relaxation lattice than the default 6 m
  const PreplanResult exact = preplan(in, o);
  ASSERT_EQ(exact.status, PreplanStatus::kOptimal) << exact.statusString();
  constexpr double kBudget = 0.05;  // [s] the pipeline's default
  ASSERT_GT(exact.timings.total_ms, 2e3 * kBudget) << "the problem is too small to test a budget";
  o.time_budget = kBudget;
  // The budget is wall-clock time: a try that the machine's scheduler starves may end before the
  // dive finds a path. That try must say so; the others must be usable with a valid bound, and at
  // least one try must be.
  double best_ms = INFINITY;
  int usable = 0;
  for (int i = 0; i < kWallTries; ++i) {
    const PreplanResult r = preplan(in, o);
    best_ms = std::min(best_ms, r.timings.total_ms);
    if (!r.usable()) {
      EXPECT_NE(r.statusString().find("the budget ran out before any path was found"),
                std::string::npos)
          << r.statusString();
      continue;
    }
    ++usable;
    if (r.budget_limited) {
      EXPECT_LE(r.lower_bound, exact.cost * (1 + kCostTol));
      EXPECT_GE(r.cost, exact.cost * (1 - kCostTol));
    }
  }
  EXPECT_GE(usable, 1) << "no try found a path within " << kBudget << " s (unlimited: dive "
                       << exact.timings.dive_ms << " ms, candidates " << exact.timings.candidates_ms
                       << " ms, graph " << exact.timings.graph_ms << " ms, total "
                       << exact.timings.total_ms << " ms)";
  EXPECT_LE(best_ms, kWallTolerance * 1e3 * kBudget);
}

TEST(Preplanner, GraphvizExportListsNodesAndEdges) {
  const World& w = streetWorld();
  PreplanInput in = streetInput(w);
  in.targets.resize(2);
  const PreplanResult r = preplan(in, PreplanOptions{});
  ASSERT_TRUE(r.usable());
  std::ostringstream os;
  writeGraphviz(r, os);
  const std::string dot = os.str();
  EXPECT_NE(dot.find("digraph"), std::string::npos);
  EXPECT_NE(dot.find("v0"), std::string::npos);
  EXPECT_NE(dot.find("color=red"), std::string::npos);
  std::size_t arrows = 0;
  for (std::size_t p = dot.find("->"); p != std::string::npos; p = dot.find("->", p + 2)) ++arrows;
  EXPECT_EQ(arrows, r.graph.edgeCount());
}

}  // namespace
}  // namespace cinechaser
