#pragma once
#include <cinechaser/core/OrientedBox.h>
#include <mrpt/graphs/CDirectedGraph.h>
#include <mrpt/math/TPoint3D.h>
#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

namespace cinechaser {

/// Outcome of a preplan. The relaxations are tried in this order (see doc/preplanning.md).
enum class PreplanStatus {
  kOptimal,            ///< exact optimum of eq. (5) under the nominal constraints
  kRelaxedFraming,     ///< cost = footage: optimum after dropping the framing window along edges
  kRelaxedVisibility,  ///< optimum after dropping the candidate visibility requirement
  kRelaxedDistance,    ///< optimum after also widening [d_l, d_u] to [relaxed_d_l, relaxed_d_u]
  kHoldNoPath,         ///< no path even relaxed: hold at v_0 (viewpoints all v_0)
  kHoldUnsafeStart,    ///< phi(v_0) < r_safe, no edge can leave v_0: hold at v_0
  kInvalidInput,       ///< bad data (NaN, no target point, chaser outside the map); no viewpoints
};

/// Name of a status in lower snake case, e.g. "optimal", "relaxed_visibility".
const char* toString(PreplanStatus s);

/// The three terms of eq. (5) and the footage terms, summed over edges (weights applied).
struct PreplanCostTerms {
  double interval = 0;     ///< sum ||v_{k-1} - v_k||^2 (reference_code: unsquared)
  double visibility = 0;   ///< sum w_v c_v(v_{k-1}, v_k)
  double tracking = 0;     ///< sum w_d (||x^_{p,k} - v_k|| - d_des)^2
  double consistency = 0;  ///< footage: sum w_c ||v_k - previous_k||^2
  double framing = 0;      ///< footage, recovering: sum w_recovery e_k^2
  double motion = 0;       ///< footage: sum w_m ||(v_k - v_{k-1}) - (x^_{p,k} - x^_{p,k-1})||^2,
                           ///< plus the travel term (w_travel)
  double total() const { return interval + visibility + tracking + consistency + framing + motion; }
};

/// Edge of the layered graph (CDirectedGraph needs a struct).
struct PreplanEdge {
  double cost = 0;         ///< c(v_{k-1}, v_k) of eq. (5)
  double interval = 0;     ///< its step term
  double visibility = 0;   ///< its w_v c_v term
  double tracking = 0;     ///< its w_d tracking term (of the head node)
  double consistency = 0;  ///< its consistency term (of the head node; footage)
  double framing = 0;      ///< its recovery framing term (of the head node; footage)
  double motion = 0;       ///< its motion term relative to the target, plus its travel term
                           ///< (footage)
};

using PreplanGraph = mrpt::graphs::CDirectedGraph<PreplanEdge>;

/// Node of the layered graph; node id = index in PreplanResult::nodes (0 = v_0).
struct PreplanNode {
  mrpt::math::TPoint3D position{0, 0, 0};
  int layer = 0;   ///< 0 = source, k = V_k
  double phi = 0;  ///< [m] collision phi at the node
  double psi =
      0;  ///< [m] psi(node; x^_{p,k}) (layer >= 1; NaN when never needed, see unchecked_visibility)
  double best_cost = 0;  ///< [-] optimal cost from v_0 (infinity: unreachable or pruned)
};

/// Statistics of one layer k (candidates V_k and edges V_{k-1} -> V_k).
struct PreplanLayerStats {
  std::size_t shell_points = 0;  ///< lattice points with d_l <= distance <= d_u
  std::size_t rejected_elevation =
      0;                            ///< of those: elevation outside [elevation_min, elevation_max]
  std::size_t rejected_bounds = 0;  ///< outside the map or the altitude bounds
  std::size_t rejected_clearance = 0;   ///< phi < r_safe
  std::size_t rejected_visibility = 0;  ///< psi <= visibility_threshold (among the checked ones)
  std::size_t unchecked_visibility =
      0;  ///< of the nodes: psi never needed (pruned or unreachable first; prune_by_bounds)
  std::size_t pruned_candidates =
      0;  ///< shell points skipped untested (search = bounded): the proven lower bound of any
          ///< path through them exceeds the incumbent's cost
  std::size_t nodes = 0;            ///< |V_k| (including the unchecked ones)
  std::size_t reachable_nodes = 0;  ///< nodes with a finite best cost
  std::size_t pruned_nodes = 0;    ///< nodes skipped: proven no better than the stage-A path (their
                                   ///< pairs are not enumerated)
  std::size_t pairs_in_range = 0;  ///< (reachable tail, node) pairs with length <= d_max
  std::size_t pruned_by_bound = 0;  ///< pairs skipped: proven lower bound >= current best
  std::size_t evaluated = 0;        ///< pairs whose exact cost was computed
  std::size_t not_improving = 0;  ///< evaluated, exact cost >= current best (clearance not needed;
                                  ///< bounded, no keep_graph: never the cheapest unchecked edge)
  std::size_t rejected_edge_clearance = 0;  ///< evaluated edges with phi < r_safe somewhere
  std::size_t rejected_edge_visibility =
      0;  ///< evaluated edges with a psi integral <= 0 (c_v infinite)
  std::size_t rejected_edge_framing =
      0;                  ///< evaluated edges leaving the framing window or closer than d_l
  std::size_t edges = 0;  ///< admissible edges kept in the graph
};

/// Wall-clock time of each phase [ms].
struct PreplanTimings {
  double candidates_ms = 0;  ///< candidate sets V_k (including their psi)
  double graph_ms = 0;       ///< edges, their costs and clearance, forward DP
  double search_ms = 0;      ///< back-tracking and the CDirectedGraph copy
  double corridors_ms = 0;   ///< corridor boxes and their certification
  double total_ms = 0;
  std::size_t psi_evaluations = 0;         ///< calls of visibility()
  std::size_t exact_clearance_checks = 0;  ///< edges decided by the exact piecewise-cubic minimum
  double dive_ms = 0;                      ///< search = bounded: the greedy dive (incumbent)
  /// search = bounded: the feasibility passes of levels whose dive found no path (in dive_ms)
  double feasibility_ms = 0;
  std::size_t feasibility_proofs = 0;  ///< levels proven without a path by a feasibility pass
  std::size_t feasibility_paths = 0;   ///< levels whose incumbent came from a feasibility pass
  std::size_t feasibility_coarse_paths = 0;  ///< ... of them: from the pass on the coarse lattice
  std::size_t dive_backtracks = 0;      ///< dive steps taken after a layer without a feasible step
  std::size_t previous_dives = 0;       ///< dives along the previous plan (one per level)
  std::size_t previous_incumbents = 0;  ///< ... whose path was cheaper than the greedy dive's
  std::size_t work = 0;  ///< work units spent (visibility() calls + edges evaluated + lattice
                         ///< points tested), the unit of PreplanOptions::work_budget
};

struct PreplanResult {
  PreplanStatus status = PreplanStatus::kInvalidInput;
  std::string message;
  std::vector<mrpt::math::TPoint3D> viewpoints;  ///< sigma = v_1..v_N
  std::vector<OrientedBox> corridors;            ///< box k around segment v_{k-1} -> v_k
  std::vector<Eigen::Matrix<double, 6, 3>> A;    ///< corridor k as A_k x <= b_k
  std::vector<Eigen::Matrix<double, 6, 1>> b;
  std::vector<double> corridor_clearance;    ///< [m] certified lower bound of phi over box k
  std::vector<bool> corridor_certified;      ///< phi >= corridor_margin proven on box k
  std::vector<bool> corridor_shrunk;         ///< box k had to be narrowed to be certified
  std::vector<double> segment_clearance;     ///< [m] exact min phi along v_{k-1} -> v_k
  std::vector<double> viewpoint_visibility;  ///< [m] psi(v_k; x^_{p,k})
  double cost = 0;                           ///< eq. (5) total of sigma
  /// Proven lower bound of the optimum (of the constraint level of `status`); equals `cost`
  /// when the search finished, less when the budget stopped it.
  double lower_bound = 0;
  bool budget_limited = false;  ///< the budget stopped the search: sigma is the best path found
                                ///< (hold_no_path: the budget ran out before any path)
  double incumbent_cost = 0;    ///< search = bounded: cost of the greedy dive's path (inf: none)
  PreplanCostTerms terms;
  std::vector<PreplanEdge> edge_costs;              ///< per segment
  std::vector<PreplanLayerStats> layers;            ///< index k-1 for layer k
  std::vector<PreplanNode> nodes;                   ///< all graph nodes (keep_graph)
  PreplanGraph graph;                               ///< admissible evaluated edges (keep_graph)
  std::vector<mrpt::graphs::TNodeID> optimal_path;  ///< node ids of v_0, v_1..v_N (keep_graph)
  PreplanTimings timings;

  /// True when viewpoints and corridors are usable by the smoother (optimal or relaxed).
  bool usable() const {
    return status == PreplanStatus::kOptimal || status == PreplanStatus::kRelaxedFraming ||
           status == PreplanStatus::kRelaxedVisibility || status == PreplanStatus::kRelaxedDistance;
  }
  /// Proven optimality gap cost - lower_bound (0 when exact).
  double gap() const { return usable() ? std::max(0.0, cost - lower_bound) : 0.0; }
  /// gap() / cost (0 when exact or cost is 0).
  double relativeGap() const { return cost > 0 ? gap() / cost : 0.0; }
  /// "status: message".
  std::string statusString() const;
  std::size_t totalNodes() const;
  std::size_t totalEdges() const;
  std::size_t totalPairs() const;
  std::size_t totalPrunedByBound() const;
};

}  // namespace cinechaser
