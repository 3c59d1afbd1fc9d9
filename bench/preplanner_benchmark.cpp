// Preplanner (paper §IV) at the Table II defaults on the default dense city world, and the
// search of the same layered graph by our forward DP vs Boost Graph Library's
// dijkstra_shortest_paths with a virtual sink (the authors' choice).
// Run: build/bench/preplanner_benchmark --benchmark_repetitions=3
// --benchmark_report_aggregates_only=true
//
// Inputs: a chase along the city's suggested target route (share/worlds/city.ini, aim point
// 0.7 m above the 0.3 m target height), target at 0.6 m/s, H = 4 s, N = 4; the chaser of
// replan i+1 is v_1 of replan i. All inputs are prepared outside the timed loops.
#include <benchmark/benchmark.h>
#include <cinechaser/core/ProcessStats.h>
// GCC 12 reports a false -Wmaybe-uninitialized inside Boost's edge iterator (boost::optional).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/dijkstra_shortest_paths.hpp>
#pragma GCC diagnostic pop
#include <cinechaser/preplanning/Preplanner.h>
#include <cinechaser/world/WorldMap.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <utility>
#include <vector>

namespace cinechaser {
namespace {

const std::string kCity = std::string(CINECHASER_SHARE_DIR) + "/worlds/city.ini";
constexpr double kAimZ = 1.0;     // [m] aim point height (target 0.3 m + 0.7 m)
constexpr double kSpeed = 0.6;    // [m/s] target speed
constexpr double kHorizon = 4.0;  // [s] H
constexpr int kReplans = 100;

struct City {
  Esdf collision, visibility;
  std::vector<PreplanInput> inputs;
};

mrpt::math::TPoint3D along(const std::vector<mrpt::math::TPoint3D>& route, double s) {
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    const double len = (route[i + 1] - route[i]).norm();
    if (s <= len || i + 2 == route.size()) {
      const double u = std::min(1.0, s / len);
      return route[i] + (route[i + 1] - route[i]) * u;
    }
    s -= len;
  }
  return route.back();
}

const City& city() {
  static const City c = [] {
    City out;
    const WorldMap map = WorldMap::loadPrimitives(kCity);
    RasterOptions ro;
    out.collision = Esdf::compute(map.rasterize(ro));
    ro.ignore_below_z = 0.0;  // the floor trap: psi uses the field without the ground
    out.visibility = Esdf::compute(map.rasterize(ro));
    const std::vector<mrpt::math::TPoint3D> route{{-12.5, -12.5, kAimZ},
                                                  {0, -12.5, kAimZ},
                                                  {0, 2.2, kAimZ},
                                                  {11.5, 2.2, kAimZ},
                                                  {11.5, 11.5, kAimZ}};
    double total = 0;
    for (std::size_t i = 0; i + 1 < route.size(); ++i) total += (route[i + 1] - route[i]).norm();
    const double step = kSpeed * kHorizon / 4;
    const double ds = (total - kSpeed * kHorizon) / kReplans;
    mrpt::math::TPoint3D chaser{-14.4, -12.5, 2.2};  // behind the start, over the street
    const PreplanOptions opts;
    for (int i = 0; i < kReplans; ++i) {
      PreplanInput in;
      in.chaser = chaser;
      in.target_start = along(route, i * ds);
      for (int k = 1; k <= 4; ++k) in.targets.push_back(along(route, i * ds + k * step));
      in.collision = &out.collision;
      in.visibility = &out.visibility;
      out.inputs.push_back(in);
      const PreplanResult r = preplan(in, opts);
      if (r.usable()) chaser = r.viewpoints.front();
    }
    return out;
  }();
  return c;
}

/// [ms] CPU time of this thread (the machine is shared: wall time is dominated by other load).
double threadCpuMs() { return 1e3 * threadCpuSeconds(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

void setGraphCounters(benchmark::State& state, const std::vector<PreplanResult>& results) {
  std::vector<double> nodes, pairs, edges, pruned, usable, psi, pruned_nodes;
  for (const auto& r : results) {
    psi.push_back(static_cast<double>(r.timings.psi_evaluations));
    double pn = 0;
    for (const auto& l : r.layers) pn += static_cast<double>(l.pruned_nodes);
    pruned_nodes.push_back(pn);
    nodes.push_back(static_cast<double>(r.totalNodes()));
    pairs.push_back(static_cast<double>(r.totalPairs()));
    edges.push_back(static_cast<double>(r.totalEdges()));
    pruned.push_back(static_cast<double>(r.totalPrunedByBound()));
    usable.push_back(r.status == PreplanStatus::kOptimal ? 1.0 : 0.0);
  }
  state.counters["nodes_median"] = median(nodes);
  state.counters["pairs_median"] = median(pairs);
  state.counters["edges_median"] = median(edges);
  state.counters["pruned_median"] = median(pruned);
  state.counters["pruned_nodes_median"] = median(pruned_nodes);
  state.counters["psi_calls_median"] = median(psi);
  double opt = 0;
  for (double u : usable) opt += u;
  state.counters["optimal_share"] = opt / std::max<std::size_t>(1, usable.size());
  double relaxed = 0, hold = 0;
  for (const auto& r : results) {
    relaxed += r.status == PreplanStatus::kRelaxedFraming ||
               r.status == PreplanStatus::kRelaxedVisibility ||
               r.status == PreplanStatus::kRelaxedDistance;
    hold += !r.usable();
  }
  state.counters["relaxed_share"] = relaxed / std::max<std::size_t>(1, results.size());
  state.counters["hold_share"] = hold / std::max<std::size_t>(1, results.size());
}

/// One preplan per iteration, cycling over the 100 inputs. Args: prune by bounds (1) or the
/// full graph (0); keep_graph; cost 0 = paper, 1 = footage with the default camera (no
/// previous plan: the inputs are independent).
void BM_PreplanCity(benchmark::State& state) {
  const City& c = city();
  PreplanOptions o;
  o.prune_by_bounds = state.range(0) != 0;
  o.keep_graph = state.range(1) != 0;
  const bool footage = state.range(2) != 0;
  o.cost = footage ? PreplanOptions::CostVariant::kFootage : PreplanOptions::CostVariant::kPaper;
  static const CameraOptions camera;
  std::vector<double> ms;
  std::vector<PreplanResult> last(c.inputs.size());
  std::size_t i = 0;
  for (auto _ : state) {
    PreplanInput in = c.inputs[i];
    if (footage) in.camera = &camera;
    const double t0 = threadCpuMs();
    PreplanResult r = preplan(in, o);
    ms.push_back(threadCpuMs() - t0);
    benchmark::DoNotOptimize(r.cost);
    last[i] = std::move(r);
    i = (i + 1) % c.inputs.size();
  }
  state.counters["cpu_median_ms"] = median(ms);
  std::sort(ms.begin(), ms.end());
  state.counters["cpu_p90_ms"] = ms.empty() ? 0.0 : ms[ms.size() * 9 / 10];
  std::vector<double> cand, graph, corr;
  std::vector<PreplanResult> done;
  for (auto& r : last)
    if (!r.layers.empty()) {
      cand.push_back(r.timings.candidates_ms);
      graph.push_back(r.timings.graph_ms + r.timings.search_ms);
      corr.push_back(r.timings.corridors_ms);
      done.push_back(std::move(r));
    }
  state.counters["candidates_ms"] = median(cand);
  state.counters["graph_dp_ms"] = median(graph);
  state.counters["corridors_ms"] = median(corr);
  setGraphCounters(state, done);
}
BENCHMARK(BM_PreplanCity)
    ->Args({1, 0, 0})
    ->Args({1, 0, 1})
    ->Args({1, 1, 0})
    ->Args({0, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(300);

// ---------------------------------------------------------------- resolution and search
/// A chase of kReplans preplans on the city at one lattice resolution, with the Table II
/// distances (city) or the SENA indoor ones (d_des 1.3, d_l 1.0, d_u 1.5, d_max 1.5, w_v 5,
/// altitude 0.6-2.0 m); cost = footage with the default camera and the previous replan's
/// viewpoints as the previous plan, as the pipeline passes them.
struct Chase {
  PreplanOptions options;
  std::vector<PreplanInput> inputs;
};

const CameraOptions& defaultCamera() {
  static const CameraOptions camera;
  return camera;
}

PreplanOptions scalingOptions(bool sena, double resolution) {
  PreplanOptions o;
  o.resolution = resolution;
  o.keep_graph = false;
  // The relaxation lattice at most 50 cells wide each way (5 m at 0.1 m), as the figures in
  // doc/performance.md were measured.
  o.relaxed_d_u = std::min(o.relaxed_d_u, 50 * resolution);
  if (sena) {
    o.d_des = 1.3;
    o.d_l = 1.0;
    o.d_u = 1.5;
    o.d_max = 1.5;
    o.w_v = 5.0;
    o.min_altitude = 0.6;
    o.max_altitude = 2.0;
  }
  return o;
}

const Chase& chase(bool sena, int resolution_cm) {
  static std::map<std::pair<bool, int>, Chase> cache;
  auto it = cache.find({sena, resolution_cm});
  if (it != cache.end()) return it->second;
  Chase out;
  out.options = scalingOptions(sena, 0.01 * resolution_cm);
  const City& c = city();
  std::vector<mrpt::math::TPoint3D> previous;
  mrpt::math::TPoint3D chaser = c.inputs.front().chaser;
  for (const PreplanInput& base : c.inputs) {
    PreplanInput in = base;
    in.chaser = chaser;
    in.camera = &defaultCamera();
    for (std::size_t k = 0; k < in.targets.size(); ++k)
      if (k + 1 < previous.size())
        in.previous.emplace_back(previous[k + 1]);
      else
        in.previous.emplace_back(std::nullopt);
    const PreplanResult r = preplan(in, out.options);
    out.inputs.push_back(in);
    // The next replan is one layer later: its t_k is this plan's t_{k+1}.
    if (r.usable()) {
      chaser = r.viewpoints.front();
      previous = r.viewpoints;
    } else {
      previous.clear();
    }
  }
  return cache.emplace(std::make_pair(sena, resolution_cm), std::move(out)).first->second;
}

/// One preplan per iteration over a chase. Args: world (0 city, 1 SENA distances), lattice
/// resolution [cm], search (0 exhaustive DP, 1 bounded, 2 bounded with a 20 ms wall budget).
/// The iterations stride evenly over the chase's inputs.
void BM_PreplanResolution(benchmark::State& state) {
  const Chase& ch = chase(state.range(0) != 0, static_cast<int>(state.range(1)));
  PreplanOptions o = ch.options;
  o.search =
      state.range(2) == 0 ? PreplanOptions::Search::kExhaustive : PreplanOptions::Search::kBounded;
  if (state.range(2) == 2) o.time_budget = 0.02;
  const std::size_t n = ch.inputs.size();
  const std::size_t stride =
      std::max<std::size_t>(1, n / std::max<std::size_t>(1, state.max_iterations));
  std::vector<double> ms, gaps, work;
  double limited = 0, optimal = 0, proofs = 0, previous = 0, wall_max = 0, corridors_max = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const double t0 = threadCpuMs();
    const PreplanResult r = preplan(ch.inputs[i], o);
    ms.push_back(threadCpuMs() - t0);
    wall_max = std::max(wall_max, r.timings.total_ms);
    corridors_max = std::max(corridors_max, r.timings.corridors_ms);
    benchmark::DoNotOptimize(r.cost);
    gaps.push_back(r.relativeGap());
    work.push_back(static_cast<double>(r.timings.work));
    limited += r.budget_limited;
    optimal += r.status == PreplanStatus::kOptimal;
    proofs += static_cast<double>(r.timings.feasibility_proofs);
    previous += static_cast<double>(r.timings.previous_incumbents);
    i = (i + stride) % n;
  }
  std::sort(ms.begin(), ms.end());
  state.counters["cpu_median_ms"] = median(ms);
  state.counters["cpu_p99_ms"] =
      ms.empty() ? 0.0 : ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  state.counters["cpu_max_ms"] = ms.empty() ? 0.0 : ms.back();
  state.counters["work_median"] = median(work);
  // The preplan's own wall clock: the largest, over the budget with one (the overrun), and the
  // largest time of the corridors (after the search's share of the budget).
  state.counters["wall_max_ms"] = wall_max;
  const double budget_s = o.budgetSeconds(0.0);
  if (budget_s > 0) state.counters["wall_max_over_budget"] = wall_max / (1e3 * budget_s);
  state.counters["corridors_max_ms"] = corridors_max;
  state.counters["limited_share"] = limited / std::max<std::size_t>(1, ms.size());
  state.counters["optimal_share"] = optimal / std::max<std::size_t>(1, ms.size());
  state.counters["gap_max_rel"] = gaps.empty() ? 0.0 : *std::max_element(gaps.begin(), gaps.end());
  // Levels proven without a path by the feasibility pass, and incumbents from the previous
  // plan, per preplan.
  state.counters["proofs_per_plan"] = proofs / std::max<std::size_t>(1, ms.size());
  state.counters["previous_incumbents_per_plan"] = previous / std::max<std::size_t>(1, ms.size());
}
BENCHMARK(BM_PreplanResolution)
    ->ArgsProduct({{0, 1}, {40, 20}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(100);
BENCHMARK(BM_PreplanResolution)
    ->ArgsProduct({{0, 1}, {10}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);

// ---------------------------------------------------------------- search on the same graph
struct FullGraphs {
  std::vector<PreplanResult> results;  // prune_by_bounds = false, keep_graph = true
};

const FullGraphs& fullGraphs() {
  static const FullGraphs g = [] {
    FullGraphs out;
    PreplanOptions o;
    o.prune_by_bounds = false;
    const City& c = city();
    for (std::size_t i = 0; i < c.inputs.size(); i += 5) {
      PreplanResult r = preplan(c.inputs[i], o);
      if (r.status == PreplanStatus::kOptimal) out.results.push_back(std::move(r));
    }
    return out;
  }();
  return g;
}

using BoostGraph =
    boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, boost::no_property,
                          boost::property<boost::edge_weight_t, double>>;

BoostGraph toBoost(const PreplanResult& r) {
  // Nodes 0..n-1 as in r.nodes, plus a virtual sink n fed by every last-layer node at cost 0.
  const std::size_t n = r.nodes.size();
  BoostGraph g(n + 1);
  int last = 0;
  for (const auto& node : r.nodes) last = std::max(last, node.layer);
  for (const auto& [ids, e] : r.graph.edges) boost::add_edge(ids.first, ids.second, e.cost, g);
  for (std::size_t id = 0; id < n; ++id)
    if (r.nodes[id].layer == last) boost::add_edge(id, n, 0.0, g);
  return g;
}

void BM_SearchForwardDp(benchmark::State& state) {
  const FullGraphs& g = fullGraphs();
  std::size_t i = 0;
  std::vector<mrpt::graphs::TNodeID> path;
  for (auto _ : state) {
    benchmark::DoNotOptimize(searchLayeredGraph(g.results[i].graph, g.results[i].nodes, &path));
    i = (i + 1) % g.results.size();
  }
  std::vector<double> nodes, edges;
  for (const auto& r : g.results) {
    nodes.push_back(static_cast<double>(r.nodes.size()));
    edges.push_back(static_cast<double>(r.graph.edgeCount()));
  }
  state.counters["nodes_median"] = median(nodes);
  state.counters["edges_median"] = median(edges);
}
BENCHMARK(BM_SearchForwardDp)->Unit(benchmark::kMicrosecond);

/// The same forward DP on a flat edge list (tail-sorted arrays built outside the timed loop),
/// i.e. with the graph in a layout as convenient as Boost's adjacency_list.
struct FlatGraph {
  std::vector<std::uint32_t> tail, head;
  std::vector<double> cost;
  std::vector<char> last;  // node is in the last layer
};

FlatGraph toFlat(const PreplanResult& r) {
  FlatGraph f;
  int last = 0;
  for (const auto& n : r.nodes) last = std::max(last, n.layer);
  for (const auto& n : r.nodes) f.last.push_back(n.layer == last);
  for (const auto& [ids, e] : r.graph.edges) {  // multimap order: sorted by tail
    f.tail.push_back(static_cast<std::uint32_t>(ids.first));
    f.head.push_back(static_cast<std::uint32_t>(ids.second));
    f.cost.push_back(e.cost);
  }
  return f;
}

void BM_SearchForwardDpFlat(benchmark::State& state) {
  const FullGraphs& g = fullGraphs();
  std::vector<FlatGraph> graphs;
  for (const auto& r : g.results) graphs.push_back(toFlat(r));
  std::size_t i = 0;
  for (auto _ : state) {
    const FlatGraph& f = graphs[i];
    std::vector<double> best(f.last.size(), std::numeric_limits<double>::infinity());
    std::vector<std::uint32_t> pred(f.last.size(), 0);
    best[0] = 0;
    for (std::size_t q = 0; q < f.tail.size(); ++q) {
      const double c = best[f.tail[q]] + f.cost[q];
      if (c < best[f.head[q]]) best[f.head[q]] = c, pred[f.head[q]] = f.tail[q];
    }
    double opt = std::numeric_limits<double>::infinity();
    for (std::size_t n = 0; n < best.size(); ++n)
      if (f.last[n]) opt = std::min(opt, best[n]);
    benchmark::DoNotOptimize(opt);
    benchmark::DoNotOptimize(pred.data());
    i = (i + 1) % graphs.size();
  }
}
BENCHMARK(BM_SearchForwardDpFlat)->Unit(benchmark::kMicrosecond);

void BM_SearchBoostDijkstra(benchmark::State& state) {
  const FullGraphs& g = fullGraphs();
  std::vector<BoostGraph> graphs;
  for (const auto& r : g.results) graphs.push_back(toBoost(r));
  // Same optimum as the forward DP (checked once, outside the timed loop).
  for (std::size_t k = 0; k < graphs.size(); ++k) {
    std::vector<double> dist(boost::num_vertices(graphs[k]));
    boost::dijkstra_shortest_paths(graphs[k], 0, boost::distance_map(dist.data()));
    const double dp = searchLayeredGraph(g.results[k].graph, g.results[k].nodes);
    if (std::abs(dist.back() - dp) > 1e-9 * std::max(1.0, dp)) {
      state.SkipWithError("Boost and the forward DP disagree");
      return;
    }
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const BoostGraph& bg = graphs[i];
    std::vector<double> dist(boost::num_vertices(bg));
    std::vector<std::size_t> pred(boost::num_vertices(bg));
    boost::dijkstra_shortest_paths(bg, 0,
                                   boost::distance_map(dist.data()).predecessor_map(pred.data()));
    benchmark::DoNotOptimize(dist.back());
    i = (i + 1) % graphs.size();
  }
}
BENCHMARK(BM_SearchBoostDijkstra)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cinechaser

BENCHMARK_MAIN();
