// Replan cost against map size: the short city chase on the default city tiled over 1, 4, 16
// and 64 times its area (argument: tiles per side). The chase runs in the middle tile, which
// keeps the city's coordinates; the rest of the map is the same city repeated.
//   nice build/bench/scaling_benchmark --benchmark_repetitions=3
// Counters: replan median and p99 (thread CPU time and wall time, ms), start-up (building
// the tiled grids and both distance fields, s), the process's peak resident memory (MB) and
// the cells of one grid. Grids at 0.2 m so that 64x fits the 2-core, 24 GB machine.
#include <benchmark/benchmark.h>

#include <cinechaser/core/ProcessStats.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/Simulator.h>
#include "ChaseStart.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <vector>

namespace cinechaser {
namespace {

const Scenario& scenario() {
  static const Scenario sc =
      loadScenario(std::string(CINECHASER_SOURCE_DIR) + "/tests/data/short_city.ini",
                   {"world.collision.resolution=0.2", "world.visibility.resolution=0.2"});
  return sc;
}

/// `tile` repeated n x n times in x and y; the copy at (n/2, n/2) keeps tile's coordinates.
OccupancyGrid tiled(const OccupancyGrid& tile, int n) {
  const GridGeometry& t = tile.geometry();
  GridGeometry g = t;
  g.nx = t.nx * n;
  g.ny = t.ny * n;
  g.min.x -= (n / 2) * t.nx * t.resolution;
  g.min.y -= (n / 2) * t.ny * t.resolution;
  OccupancyGrid out(g);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) out.setCell(i, j, k, tile.cell(i % t.nx, j % t.ny, k));
  return out;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

struct TiledWorld {
  int n = 0;
  double startup_s = 0;
  std::size_t cells = 0;
  std::unique_ptr<Esdf> collision, visibility;
};

/// The world of the current size (the previous one is freed first).
TiledWorld& world(int n) {
  static TiledWorld w;
  if (w.n == n) return w;
  w = TiledWorld{};
  const Scenario& sc = scenario();
  const auto t0 = std::chrono::steady_clock::now();
  {
    const OccupancyGrid c = tiled(sc.collision_grid, n);
    w.cells = c.geometry().size();
    w.collision = std::make_unique<Esdf>(Esdf::compute(c));
  }
  {
    const OccupancyGrid v = tiled(sc.visibility_grid, n);
    w.visibility = std::make_unique<Esdf>(Esdf::compute(v));
  }
  w.startup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  w.n = n;
  return w;
}

void BM_ReplanOnTiledCity(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scenario& sc = scenario();
  TiledWorld& w = world(n);
  const Timestamp t0 = timestampFromSeconds(1.0e9);
  const double period = sc.chase.pipeline.replan_period;
  std::unique_ptr<ChasePipeline> p;
  double t = 0;
  auto restart = [&] { p = startChase(sc, *w.collision, *w.visibility, t0, t); };
  std::vector<double> cpu_ms, wall_ms;
  std::size_t adopted = 0;
  for (auto _ : state) {
    if (!p || t + period > sc.target.endTime()) restart();
    const double t_next = t + period;
    for (double to = t + 0.1; to <= t_next + 1e-9; to += 0.1)
      p->addObservation({addSeconds(t0, to), sc.target.position(to)});
    t = t_next;
    const double c0 = threadCpuSeconds();
    const auto w0 = std::chrono::steady_clock::now();
    const StepReport r = p->step(addSeconds(t0, t));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    const double cpu = threadCpuSeconds() - c0;
    if (r.replanned) {
      cpu_ms.push_back(1e3 * cpu);
      wall_ms.push_back(1e3 * wall);
      adopted += r.adopted;
    }
  }
  if (cpu_ms.empty()) {
    state.SkipWithError("no replan");
    return;
  }
  state.SetLabel(std::to_string(n * n) + "x area");
  state.counters["cpu_median_ms"] = percentile(cpu_ms, 0.5);
  state.counters["cpu_p99_ms"] = percentile(cpu_ms, 0.99);
  state.counters["wall_median_ms"] = percentile(wall_ms, 0.5);
  state.counters["wall_p99_ms"] = percentile(wall_ms, 0.99);
  state.counters["replans"] = static_cast<double>(cpu_ms.size());
  state.counters["adopted"] = static_cast<double>(adopted);
  state.counters["startup_s"] = w.startup_s;
  state.counters["peak_rss_mb"] = peakResidentMemoryMb();
  state.counters["cells"] = static_cast<double>(w.cells);
}
BENCHMARK(BM_ReplanOnTiledCity)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Iterations(300)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cinechaser

BENCHMARK_MAIN();
