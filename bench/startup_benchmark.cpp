// Start-up of a run up to its first result: the default scenario (config/default.ini) on the
// default city whose [bounds] are scaled by the argument on every axis (1: the shipped city, 10:
// bounds ten times the content), from the INI file to the first replan's plan. The whole
// start-up and each of its parts are timed; peak_rss_mb is the process's peak resident memory
// after the benchmark (it only grows over a run of several benchmarks). CPU times are the
// process's (the distance fields are built on several threads).
//   build/bench/startup_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cinechaser/core/ProcessStats.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/ScenarioChecks.h>
#include <cinechaser/simulation/Simulator.h>
#include <cinechaser/world/WorldMap.h>
#include "ChaseStart.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace cinechaser {
namespace {

const std::string kDefaultIni = std::string(CINECHASER_SOURCE_DIR) + "/config/default.ini";

/// The city with its [bounds] scaled by `factor` (written once per factor; the content is the
/// same).
std::string cityWithBounds(int factor) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("cinechaser_startup_city_x" + std::to_string(factor) + ".ini"))
                               .string();
  std::ifstream in(std::string(CINECHASER_SOURCE_DIR) + "/share/worlds/city.ini");
  std::ostringstream out;
  for (std::string line; std::getline(in, line);) {
    if (line == "min = -15 -15 -0.2")
      line = "min = " + std::to_string(-15 * factor) + " " + std::to_string(-15 * factor) + " -0.2";
    else if (line == "max = 15 15 7")
      line = "max = " + std::to_string(15 * factor) + " " + std::to_string(15 * factor) + " " +
             std::to_string(factor == 1 ? 7.0 : 6.2 * factor);  // content: 6.2 m tall
    out << line << '\n';
  }
  std::ofstream(path) << out.str();
  return path;
}

std::vector<std::string> overrides(int factor) {
  return {"world.path=" + cityWithBounds(factor), "output.video=none", "output.scene3d=false"};
}

void addMemory(benchmark::State& state) { state.counters["peak_rss_mb"] = peakResidentMemoryMb(); }

// From the INI file to the first replan's result: what a user waits for.
void BM_StartUpToFirstResult(benchmark::State& state) {
  const auto o = overrides(static_cast<int>(state.range(0)));
  const Timestamp t0 = timestampFromSeconds(1.0e9);
  std::size_t cells = 0;
  for (auto _ : state) {
    const Scenario sc = loadScenario(kDefaultIni, o);
    double t = 0;
    const auto p = startChase(sc, *sc.collision, *sc.visibility, t0, t);
    benchmark::DoNotOptimize(p.get());
    cells = sc.collision_grid.geometry().size();
  }
  state.counters["cells_per_field"] = static_cast<double>(cells);
  addMemory(state);
}
BENCHMARK(BM_StartUpToFirstResult)
    ->Arg(1)
    ->Arg(10)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// The parts: loading the scenario (map, target, both rasters, both fields, checks) ...
void BM_StartUpLoadScenario(benchmark::State& state) {
  const auto o = overrides(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(loadScenario(kDefaultIni, o).collision.get());
  addMemory(state);
}
BENCHMARK(BM_StartUpLoadScenario)
    ->Arg(1)
    ->Arg(10)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

/// One loaded scenario per bounds factor, for the parts below.
const Scenario& loaded(int factor) {
  static std::map<int, Scenario> cache;
  auto it = cache.find(factor);
  if (it == cache.end())
    it = cache.emplace(factor, loadScenario(kDefaultIni, overrides(factor))).first;
  return it->second;
}

// ... of which: reading the map and rasterising the two grids with the flight envelope ...
void BM_StartUpRasterize(benchmark::State& state) {
  const int factor = static_cast<int>(state.range(0));
  const Scenario& sc = loaded(factor);
  const WorldMap map = WorldMap::loadPrimitives(cityWithBounds(factor));
  const FlightEnvelope e = flightEnvelope(sc.target.points(), sc.chase, sc.simulation.harness);
  for (auto _ : state) {
    Scenario out;
    rasterizeWorld(map, sc.config, out, &e);
    benchmark::DoNotOptimize(out.visibility_grid.geometry().size());
  }
}
BENCHMARK(BM_StartUpRasterize)
    ->Arg(1)
    ->Arg(10)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// ... the two distance fields ...
void BM_StartUpFields(benchmark::State& state) {
  Scenario sc = loaded(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    computeFields(sc);
    benchmark::DoNotOptimize(sc.visibility.get());
  }
}
BENCHMARK(BM_StartUpFields)
    ->Arg(1)
    ->Arg(10)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// ... the checks before the run ...
void BM_StartUpChecks(benchmark::State& state) {
  const Scenario& sc = loaded(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(checkBeforeRun(sc, sc.simulation.harness, CheckKeys{}).size());
}
BENCHMARK(BM_StartUpChecks)
    ->Arg(1)
    ->Arg(10)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

// ... and the first replan.
void BM_StartUpFirstReplan(benchmark::State& state) {
  const Scenario& sc = loaded(static_cast<int>(state.range(0)));
  const Timestamp t0 = timestampFromSeconds(1.0e9);
  for (auto _ : state) {
    double t = 0;
    benchmark::DoNotOptimize(startChase(sc, *sc.collision, *sc.visibility, t0, t).get());
  }
}
BENCHMARK(BM_StartUpFirstReplan)
    ->Arg(1)
    ->Arg(10)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cinechaser

BENCHMARK_MAIN();
