// ESDF build (ours vs DynamicEDT3D on the same cells), psi per ray and visibility fields.
// Run: build/bench/esdf_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// (incremental update: ours vs a full rebuild vs DynamicEDT3D's update() on the same change)
#include <DynamicEdtReference.h>
#include <benchmark/benchmark.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/IncrementalEsdf.h>
#include <cinechaser/world/Visibility.h>
#include <cinechaser/world/WorldMap.h>
#include <dynamicEDT3D/dynamicEDTOctomap.h>
#include <octomap/OcTree.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <random>

namespace cinechaser {
namespace {

const std::string kCity = std::string(CINECHASER_SHARE_DIR) + "/worlds/city.ini";
const std::string kGeb079 = std::string(CINECHASER_SHARED_DATA_DIR) + "/geb079.bt";

// Cases (first argument): 0 city at 0.1 m, 1 city at 0.2 m, 2 geb079 at its native 0.08 m.
const char* kCaseNames[] = {"city/0.1m", "city/0.2m", "geb079/0.08m"};

const OccupancyGrid* grid(int c) {
  static std::map<int, OccupancyGrid> cache;
  auto it = cache.find(c);
  if (it != cache.end()) return &it->second;
  if (c == 2 && !std::filesystem::exists(kGeb079)) return nullptr;
  const WorldMap map = c == 2 ? WorldMap::loadOctoMap(kGeb079) : WorldMap::loadPrimitives(kCity);
  RasterOptions o;
  o.resolution = c == 0 ? 0.1 : c == 1 ? 0.2 : 0.08;
  return &cache.emplace(c, map.rasterize(o)).first->second;
}

bool prepare(benchmark::State& state, const OccupancyGrid*& g) {
  g = grid(static_cast<int>(state.range(0)));
  if (!g) {
    state.SkipWithError("geb079.bt not found");
    return false;
  }
  state.SetLabel(std::string(kCaseNames[state.range(0)]) + " " +
                 std::to_string(g->geometry().size()) + " cells");
  return true;
}

/// The options of our field: the cap in dm from `arg` (0: the default, 50 m).
EsdfOptions capped(std::int64_t arg, int threads) {
  EsdfOptions o;
  if (arg > 0) o.max_distance = 0.1 * static_cast<double>(arg);
  o.threads = threads;
  return o;
}

/// Second argument: EsdfOptions::threads (1: the single-thread figure compared with
/// DynamicEDT3D, which is single-threaded; 0: one per core); third: the cap in dm (0: 50 m).
void BM_EsdfOurs(benchmark::State& state) {
  const OccupancyGrid* g;
  if (!prepare(state, g)) return;
  const EsdfOptions o = capped(state.range(2), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    Esdf e = Esdf::compute(*g, o);
    benchmark::DoNotOptimize(e.data().data());
  }
}
BENCHMARK(BM_EsdfOurs)
    ->ArgsProduct({{0, 1, 2}, {1, 0}, {0}})
    ->Args({0, 1, 20})
    ->Args({2, 1, 20})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// DynamicEDT3D on the same cells; its bool*** input is built outside the timed region.
/// Second argument: cap [m] (2 = the authors' setting, 100 = no cap on these grids).
void BM_EsdfDynamicEdt(benchmark::State& state) {
  const OccupancyGrid* g;
  if (!prepare(state, g)) return;
  const double cap = static_cast<double>(state.range(1));
  for (auto _ : state) {
    state.PauseTiming();
    bool*** input = dynamicEdtInput(*g);
    state.ResumeTiming();
    auto edt = runDynamicEdt(g->geometry(), input, cap);
    benchmark::DoNotOptimize(edt.get());
    state.PauseTiming();
    edt.reset();  // freeing its arrays is not part of the build
    state.ResumeTiming();
  }
}
BENCHMARK(BM_EsdfDynamicEdt)
    ->ArgsProduct({{0, 1, 2}, {2, 100}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The authors' pipeline on geb079: DynamicEDTOctomap reading the octree (2 m cap).
void BM_EsdfDynamicEdtOctomapGeb079(benchmark::State& state) {
  if (!std::filesystem::exists(kGeb079)) {
    state.SkipWithError("geb079.bt not found");
    return;
  }
  static octomap::OcTree tree(0.08);
  static const bool loaded = tree.readBinary(kGeb079);
  if (!loaded) {
    state.SkipWithError("cannot read geb079.bt");
    return;
  }
  double x0, y0, z0, x1, y1, z1;
  tree.getMetricMin(x0, y0, z0);
  tree.getMetricMax(x1, y1, z1);
  const float h = 0.04f;
  for (auto _ : state) {
    DynamicEDTOctomap edt(2.0f, &tree, octomap::point3d(x0 + h, y0 + h, z0 + h),
                          octomap::point3d(x1 - h, y1 - h, z1 - h), false);
    edt.update(true);
    benchmark::DoNotOptimize(&edt);
  }
}
BENCHMARK(BM_EsdfDynamicEdtOctomapGeb079)->Unit(benchmark::kMillisecond);

/// Our octree rasterisation (the input step of BM_EsdfOurs on geb079).
void BM_RasterizeGeb079(benchmark::State& state) {
  if (!std::filesystem::exists(kGeb079)) {
    state.SkipWithError("geb079.bt not found");
    return;
  }
  static const WorldMap map = WorldMap::loadOctoMap(kGeb079);
  RasterOptions o;
  o.resolution = 0.08;
  for (auto _ : state) {
    OccupancyGrid g = map.rasterize(o);
    benchmark::DoNotOptimize(g.data().data());
  }
}
BENCHMARK(BM_RasterizeGeb079)->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------- incremental update

/// The changed region: a cube of `side` cells in free space, nearest to the middle of the
/// grid among the cells at least 0.6 m from obstacles.
std::vector<CellChange> cubeChange(const OccupancyGrid& g, int side, OccupancyGrid::Cell cell) {
  static std::map<const OccupancyGrid*, std::array<int, 3>> corner;
  auto it = corner.find(&g);
  if (it == corner.end()) {
    const GridGeometry& geo = g.geometry();
    EsdfOptions o;
    o.threads = 1;
    const Esdf e = Esdf::compute(g, o);
    double best = std::numeric_limits<double>::infinity();
    std::array<int, 3> c{0, 0, 0};
    for (int k = 0; k + side <= geo.nz; ++k)
      for (int j = 0; j + side <= geo.ny; ++j)
        for (int i = 0; i + side <= geo.nx; ++i) {
          const int h = side / 2;
          if (e.cellDistance(i + h, j + h, k + h) < 0.6 + h * geo.resolution) continue;
          const double d =
              std::hypot(i + h - geo.nx / 2.0, j + h - geo.ny / 2.0, k + h - geo.nz / 2.0);
          if (d < best) best = d, c = {i, j, k};
        }
    it = corner.emplace(&g, c).first;
  }
  std::vector<CellChange> out;
  const auto& c = it->second;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) out.push_back({c[0] + i, c[1] + j, c[2] + k, cell});
  return out;
}

/// One change per iteration, alternately adding and removing a cube of 4^3 cells (0.4 m at
/// 0.1 m, 0.32 m on geb079), so the map returns to the start every two iterations. Second
/// argument: the cap in dm (20: DynamicEDT3D's 2 m; 0: the default 50 m, no cap on these maps).
void BM_EsdfIncrementalUpdate(benchmark::State& state) {
  const OccupancyGrid* g;
  if (!prepare(state, g)) return;
  IncrementalEsdf inc(*g, capped(state.range(1), 1));
  const auto add = cubeChange(*g, 4, OccupancyGrid::kOccupied);
  const auto remove = cubeChange(*g, 4, OccupancyGrid::kFree);
  std::size_t n = 0, changed = 0, rows = 0, columns = 0, pillars = 0, cells = 0;
  for (auto _ : state) {
    const EsdfUpdateStats st = inc.update(n++ % 2 == 0 ? add : remove);
    changed += st.changed_cells;
    rows += st.rows;
    columns += st.columns;
    pillars += st.pillars;
    cells += st.recomputedCells();
  }
  const double per = 1.0 / static_cast<double>(std::max<std::size_t>(1, n));
  state.counters["changed_cells"] = per * changed;
  state.counters["x_lines"] = per * rows;
  state.counters["y_lines"] = per * columns;
  state.counters["z_lines"] = per * pillars;
  state.counters["transformed_cells"] = per * cells;
}
BENCHMARK(BM_EsdfIncrementalUpdate)->ArgsProduct({{0, 2}, {20, 0}})->Unit(benchmark::kMicrosecond);

/// DynamicEDT3D's own incremental update() on the same change (second argument: cap [m]).
void BM_EsdfDynamicEdtUpdate(benchmark::State& state) {
  const OccupancyGrid* g;
  if (!prepare(state, g)) return;
  const auto edt =
      runDynamicEdt(g->geometry(), dynamicEdtInput(*g), static_cast<double>(state.range(1)));
  const auto cube = cubeChange(*g, 4, OccupancyGrid::kOccupied);
  std::size_t n = 0;
  for (auto _ : state) {
    const bool add = n++ % 2 == 0;
    for (const CellChange& c : cube)
      add ? edt->occupyCell(c.i, c.j, c.k) : edt->clearCell(c.i, c.j, c.k);
    edt->update(true);
  }
}
BENCHMARK(BM_EsdfDynamicEdtUpdate)->ArgsProduct({{0, 2}, {2, 100}})->Unit(benchmark::kMicrosecond);

// ---------------------------------------------------------------- psi

/// The city's visibility field (floor removed) at 0.1 m.
const Esdf& cityVisibilityEsdf() {
  static const Esdf e = [] {
    RasterOptions o;
    o.resolution = 0.1;
    o.ignore_below_z = 0.0;
    return Esdf::compute(WorldMap::loadPrimitives(kCity).rasterize(o));
  }();
  return e;
}

/// Fixed-seed pairs: a target at 0.3 m in free space, a camera 1-4 m away at 1-4 m height.
struct Ray {
  mrpt::math::TPoint3D c, p;
};
const std::vector<Ray>& rays() {
  static const std::vector<Ray> r = [] {
    std::vector<Ray> out;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> xy(-14, 14), d(1, 4), ang(0, 2 * M_PI), h(1, 4);
    const Esdf& e = cityVisibilityEsdf();
    while (out.size() < 4096) {
      const mrpt::math::TPoint3D p{xy(rng), xy(rng), 0.3};
      if (e.distance(p) < 0.3) continue;
      const double a = ang(rng), dist = d(rng);
      const double z = std::min(h(rng), 0.3 + 0.95 * dist);
      const double horiz = std::sqrt(std::max(0.0, dist * dist - (z - 0.3) * (z - 0.3)));
      out.push_back({{p.x + horiz * std::cos(a), p.y + horiz * std::sin(a), z}, p});
    }
    return out;
  }();
  return r;
}

template <double (*F)(const Esdf&, const mrpt::math::TPoint3D&, const mrpt::math::TPoint3D&)>
void BM_VisibilityRay(benchmark::State& state) {
  const Esdf& e = cityVisibilityEsdf();
  const auto& r = rays();
  std::size_t n = 0;
  for (auto _ : state) {
    const Ray& q = r[n++ & (r.size() - 1)];
    benchmark::DoNotOptimize(F(e, q.c, q.p));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_TEMPLATE(BM_VisibilityRay, visibility)->Name("BM_VisibilityRay/skipping");
BENCHMARK_TEMPLATE(BM_VisibilityRay, visibilityReference)->Name("BM_VisibilityRay/every_voxel");

/// A 10 m x 10 m x 4 m local grid (z 0.5..4.5) around a target in the central alley.
GridGeometry localGrid(double res, const mrpt::math::TPoint3D& t) {
  return GridGeometry::covering({t.x - 5, t.y - 5, 0.5}, {t.x + 5, t.y + 5, 4.5}, res);
}
const mrpt::math::TPoint3D kFieldTarget{0, -6, 0.3};

/// Argument: resolution in cm (40 or 20).
void BM_VisibilityField(benchmark::State& state) {
  const Esdf& e = cityVisibilityEsdf();
  const GridGeometry local = localGrid(state.range(0) / 100.0, kFieldTarget);
  for (auto _ : state) {
    VisibilityField f = computeVisibilityField(e, kFieldTarget, local);
    benchmark::DoNotOptimize(f.psi.data());
  }
  state.SetLabel(std::to_string(local.size()) + " cells");
  state.SetItemsProcessed(state.iterations() * local.size());
}
BENCHMARK(BM_VisibilityField)->Arg(40)->Arg(20)->Unit(benchmark::kMicrosecond);

/// Baseline: one visibility() call per cell centre.
void BM_VisibilityFieldPerRay(benchmark::State& state) {
  const Esdf& e = cityVisibilityEsdf();
  const GridGeometry local = localGrid(state.range(0) / 100.0, kFieldTarget);
  std::vector<float> psi(local.size());
  for (auto _ : state) {
    for (int k = 0; k < local.nz; ++k)
      for (int j = 0; j < local.ny; ++j)
        for (int i = 0; i < local.nx; ++i)
          psi[local.index(i, j, k)] =
              static_cast<float>(visibility(e, local.cellCenter(i, j, k), kFieldTarget));
    benchmark::DoNotOptimize(psi.data());
  }
  state.SetLabel(std::to_string(local.size()) + " cells");
  state.SetItemsProcessed(state.iterations() * local.size());
}
BENCHMARK(BM_VisibilityFieldPerRay)->Arg(40)->Arg(20)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace cinechaser

BENCHMARK_MAIN();
