// The online map's update per depth scan (OctoMap ray casting + both incremental fields) on
// the default city at 0.1 m, for a drone flying 10 m down the south street at 1 m/s with the
// default sensor (48 x 32 rays, 90 x 60 deg, 8 m, 10 Hz): 100 scans from an empty map, or from
// a prior that already holds the true map. The scans are cast before timing.
#include <benchmark/benchmark.h>
#include <cinechaser/simulation/DepthSensor.h>
#include <cinechaser/world/WorldMap.h>

#include <memory>

namespace cinechaser {
namespace {

const std::string kCity = std::string(CINECHASER_SHARE_DIR) + "/worlds/city.ini";
constexpr int kScans = 100;

struct Fixture {
  OccupancyGrid truth;
  std::vector<DepthScan> scans;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    RasterOptions o = RasterOptions::collisionDefaults();
    o.resolution = 0.1;
    x.truth = WorldMap::loadPrimitives(kCity).rasterize(o);
    DepthSensor sensor(x.truth, MappingOptions{});
    for (int n = 0; n < kScans; ++n)
      x.scans.push_back(sensor.scan({{-12.5 + 0.1 * n, -12.5, 2.0}, 0.0, 13.0 * M_PI / 180}));
    return x;
  }();
  return f;
}

/// Argument: 0 no prior (all unknown), 1 the true map as prior.
void BM_OnlineMapScanSequence(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t changes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    OnlineMapSetup s;
    s.geometry = f.truth.geometry();
    s.prior = state.range(0) == 1 ? &f.truth : nullptr;
    s.start = f.scans.front().pose.position;
    auto map = std::make_unique<OnlineMap>(s);
    changes = 0;
    state.ResumeTiming();
    for (const auto& scan : f.scans) changes += map->insert(scan.world).collision_changes;
    benchmark::DoNotOptimize(map->collisionField().data().data());
    state.PauseTiming();
    map.reset();
    state.ResumeTiming();
  }
  state.counters["scans"] = kScans;
  state.counters["collision_changes"] = static_cast<double>(changes);
  state.SetLabel(state.range(0) == 1 ? "prior = true map" : "no prior");
}
BENCHMARK(BM_OnlineMapScanSequence)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cinechaser

BENCHMARK_MAIN();
