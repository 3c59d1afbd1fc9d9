// The online map's update per depth scan (OctoMap ray casting + both incremental fields) on
// the default city at 0.2 m and 0.1 m, for a drone flying 10 m down the south street at 1 m/s with
// the default sensor (48 x 32 rays, 90 x 60 deg, 8 m, 10 Hz): 100 scans from an empty map, or from
// a prior that already holds the true map. The scans are cast before timing.
#include <benchmark/benchmark.h>
#include <cinechaser/core/ProcessStats.h>
#include <cinechaser/prediction/PredictionOptions.h>
#include <cinechaser/simulation/DepthSensor.h>
#include <cinechaser/world/WorldMap.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

namespace cinechaser {
namespace {

const std::string kCity = std::string(CINECHASER_SHARE_DIR) + "/worlds/city.ini";
constexpr int kScans = 100;

struct Fixture {
  OccupancyGrid truth;
  std::vector<DepthScan> scans;
};

/// The city at `resolution` [m] and the scans cast on it.
const Fixture& fixture(double resolution) {
  static std::map<double, Fixture> cache;
  if (cache.count(resolution)) return cache.at(resolution);
  Fixture& f = cache[resolution];
  f = [&] {
    Fixture x;
    RasterOptions o = RasterOptions::collisionDefaults();
    o.resolution = resolution;
    x.truth = WorldMap::loadPrimitives(kCity).rasterize(o);
    DepthSensor sensor(x.truth, MappingOptions{});
    for (int n = 0; n < kScans; ++n)
      x.scans.push_back(sensor.scan({{-12.5 + 0.1 * n, -12.5, 2.0}, 0.0, 13.0 * M_PI / 180}));
    return x;
  }();
  return f;
}

/// Arguments: 0 no prior (all unknown) or 1 the true map as prior; the resolution in cm; the
/// fields' cap in dm (0: EsdfOptions' default, 50 m: no cap on this map); 1 for the caps the
/// chase's readers need (OnlineMapSetup::capToReaders with obstacle_epsilon 0.5 m, as the
/// online runs), 0 for that one cap on all three fields.
void BM_OnlineMapScanSequence(benchmark::State& state) {
  const Fixture& f = fixture(0.01 * static_cast<double>(state.range(1)));
  std::size_t changes = 0;
  double insert_ms = 0, fields_ms = 0;
  std::size_t cells[3] = {0, 0, 0};  // transformed by the collision, visibility, obstacle fields
  std::vector<double> per_scan;
  float max_psi = 0;  // the largest visibility phi at the end, a bound of every psi
  for (auto _ : state) {
    state.PauseTiming();
    OnlineMapSetup s;
    s.geometry = f.truth.geometry();
    s.prior = state.range(0) == 1 ? &f.truth : nullptr;
    s.start = f.scans.front().pose.position;
    if (state.range(2) > 0) s.esdf.max_distance = 0.1 * static_cast<double>(state.range(2));
    s.esdf.threads = 1;
    if (state.range(3) == 1) s.capToReaders(PredictionOptions{}.obstacle_epsilon);
    auto map = std::make_unique<OnlineMap>(s);
    changes = 0;
    insert_ms = fields_ms = 0;
    cells[0] = cells[1] = cells[2] = 0;
    per_scan.clear();
    state.ResumeTiming();
    for (const auto& scan : f.scans) {
      const double t0 = threadCpuSeconds();
      const MapUpdateStats st = map->insert(scan.world);
      per_scan.push_back(1e3 * (threadCpuSeconds() - t0));
      changes += st.collision_changes;
      insert_ms += st.insert_ms;
      fields_ms += st.fields_ms;
      cells[0] += st.collision_cells, cells[1] += st.visibility_cells;
      cells[2] += st.obstacle_cells;
    }
    benchmark::DoNotOptimize(map->collisionField().data().data());
    state.PauseTiming();
    const auto& vis = map->visibilityField().data();
    max_psi = *std::max_element(vis.begin(), vis.end());
    map.reset();
    state.ResumeTiming();
  }
  state.counters["scans"] = kScans;
  state.counters["collision_changes"] = static_cast<double>(changes);
  state.counters["insert_ms_per_scan"] = insert_ms / kScans;  // wall, as MapUpdateStats
  state.counters["fields_ms_per_scan"] = fields_ms / kScans;
  state.counters["collision_cells_per_scan"] = static_cast<double>(cells[0]) / kScans;
  state.counters["visibility_cells_per_scan"] = static_cast<double>(cells[1]) / kScans;
  state.counters["obstacle_cells_per_scan"] = static_cast<double>(cells[2]) / kScans;
  std::sort(per_scan.begin(), per_scan.end());
  const auto quantile = [&](double q) {
    return per_scan[static_cast<std::size_t>(std::ceil(q * per_scan.size())) - 1];
  };
  state.counters["cpu_ms_median"] = quantile(0.5);  // CPU time of one insert, over the scans
  state.counters["cpu_ms_p99"] = quantile(0.99);
  state.counters["cpu_ms_max"] = per_scan.back();
  state.counters["max_visibility_phi_m"] = max_psi;
  state.SetLabel(std::string(state.range(0) == 1 ? "prior = true map, " : "no prior, ") +
                 std::to_string(f.truth.geometry().size()) + " cells");
}
BENCHMARK(BM_OnlineMapScanSequence)
    ->ArgsProduct({{0, 1}, {20, 10}, {0, 10, 20, 40}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cinechaser

BENCHMARK_MAIN();
