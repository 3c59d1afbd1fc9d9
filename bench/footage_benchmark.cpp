// The cost of the footage against the run it films, on the default scenario (config/default.ini,
// what scripts/run runs): one onboard frame at several sizes with each renderer (raster of the
// voxel mesh, sphere tracing of the field), one as the video renders it, the same on the real
// OctoMap geb079 (the playback share/playback/geb079_corridor.ini), the voxel mesh's construction,
// a whole run written without video, and the same run with the onboard video at 320 x 240 and 10
// fps by each renderer. The ratio of a run with video to the run without is the slowdown that the
// video adds. Times are wall and process CPU (frames: the threads argument, 0 for one per core;
// runs: [output] render_threads, 1 by default).
//   build/bench/footage_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <cinechaser/report/ChaseRun.h>
#include <cinechaser/report/OnboardView.h>
#include <cinechaser/report/VoxelMesh.h>
#include <cinechaser/simulation/PlaybackRun.h>
#include <cinechaser/simulation/PlaybackScenario.h>
#include <cinechaser/simulation/Scenario.h>

#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

namespace cinechaser {
namespace {

// BM_Run's argument: 0 off, 1 raster, 2 sphere_trace.
const char* videoArg(int64_t v) { return v == 0 ? "off" : "onboard"; }
const char* rendererArg(int64_t v) { return v == 2 ? "sphere_trace" : "raster"; }
// BM_OnboardFrame's `sphere` argument: 0 raster, 1 sphere_trace.
OnboardRenderer renderer(int64_t v) {
  return v == 1 ? OnboardRenderer::kSphereTrace : OnboardRenderer::kRaster;
}

Scenario defaultScenario(int64_t video) {
  // [output] of config/default.ini is replaced by the benchmark's own choice.
  return loadScenario(std::string(CINECHASER_SOURCE_DIR) + "/config/default.ini",
                      {std::string("output.video=") + videoArg(video),
                       std::string("output.renderer=") + rendererArg(video), "output.scene3d=false",
                       "output.video_width=320", "output.video_height=240", "output.video_fps=10",
                       "simulation.progress=false"});
}

// What a frame is rendered from: a scenario's visibility field, its grid's mesh, and the samples
// of a recorded run.
struct FrameSource {
  const Scenario* scenario = nullptr;
  VoxelMesh mesh;
  RunRecord run;
  OnboardWorld world() const {
    return {scenario->visibility.get(), groundHeight(scenario->collision_grid), &mesh};
  }
};

const FrameSource& city() {
  static const Scenario sc = defaultScenario(0);
  static const auto source = [] {
    auto s = std::make_unique<FrameSource>();
    s->scenario = &sc;
    s->mesh = meshOccupiedVoxels(sc.visibility_grid);
    Scenario shorter = sc;
    shorter.simulation.duration = 30;  // the first 30 s of the default run
    s->run = simulate(shorter);
    return s;
  }();
  return *source;
}

const FrameSource& geb079() {
  static const PlaybackScenario ps = loadPlaybackScenario(
      std::string(CINECHASER_SOURCE_DIR) + "/share/playback/geb079_corridor.ini",
      {"playback.duration=30"});
  static const auto source = [] {
    auto s = std::make_unique<FrameSource>();
    s->scenario = &ps.scenario;
    s->mesh = meshOccupiedVoxels(ps.scenario.visibility_grid);
    s->run = replay(ps);
    return s;
  }();
  return *source;
}

// One frame from the poses of a recorded run (every 20th sample, cycling). Arguments: width
// (height 3/4 of it), renderer (0 raster, 1 sphere trace), threads (0: one per core). `as_video`:
// rendered as the video renders it (YCbCr planes, no depth or kinds).
void renderFrames(benchmark::State& state, const FrameSource& src, bool as_video = false) {
  const OnboardWorld world = src.world();
  OnboardViewOptions view;
  if (as_video) {
    view.colours = FrameColours::kYCbCrPlanes;
    view.depth_and_kind = false;
  }
  view.width = static_cast<int>(state.range(0));
  view.height = view.width * 3 / 4;
  view.renderer = renderer(state.range(1));
  view.threads = static_cast<int>(state.range(2));
  const auto& S = src.run.samples;
  std::size_t i = 0;
  for (auto _ : state) {
    const RunSample& s = S[i];
    i = (i + 20) % S.size();
    const OnboardFrame fr =
        renderOnboardView(world, s, cameraPoseAt(s), src.scenario->chase.camera, view);
    benchmark::DoNotOptimize(fr.image.data);
  }
  state.counters["quads"] = static_cast<double>(src.mesh.quads.size());
}
void BM_OnboardFrame(benchmark::State& state) { renderFrames(state, city()); }
void BM_OnboardFrameGeb079(benchmark::State& state) { renderFrames(state, geb079()); }
void BM_OnboardVideoFrame(benchmark::State& state) { renderFrames(state, city(), true); }
BENCHMARK(BM_OnboardFrame)
    ->ArgNames({"width", "sphere", "threads"})
    ->Args({160, 0, 0})
    ->Args({320, 0, 0})
    ->Args({320, 0, 1})
    ->Args({640, 0, 0})
    ->Args({160, 1, 0})
    ->Args({320, 1, 0})
    ->Args({640, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_OnboardVideoFrame)
    ->ArgNames({"width", "sphere", "threads"})
    ->Args({320, 0, 1})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_OnboardFrameGeb079)
    ->ArgNames({"width", "sphere", "threads"})
    ->Args({320, 0, 0})
    ->Args({320, 0, 1})
    ->Args({320, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// The mesh of the visibility grid, built once per run by the raster renderer: 0 city, 1 geb079.
void BM_VoxelMesh(benchmark::State& state) {
  const FrameSource& src = state.range(0) == 0 ? city() : geb079();
  std::size_t quads = 0;
  for (auto _ : state) {
    const VoxelMesh mesh = meshOccupiedVoxels(src.scenario->visibility_grid);
    quads = mesh.quads.size();
    benchmark::DoNotOptimize(quads);
  }
  state.counters["quads"] = static_cast<double>(quads);
  state.counters["cells"] = static_cast<double>(src.scenario->visibility_grid.geometry().size());
}
BENCHMARK(BM_VoxelMesh)
    ->ArgName("geb079")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// A whole run, simulated and written (runScenario), without video (0), with the onboard video at
// 320 x 240, 10 fps by the raster renderer (1) and by the sphere tracer (2).
void BM_Run(benchmark::State& state) {
  const Scenario sc = defaultScenario(state.range(0));
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("cinechaser_footage_benchmark." + std::to_string(::getpid())))
                              .string();
  for (auto _ : state) {
    const RunOutput r = runScenario(sc, out);
    benchmark::DoNotOptimize(r.metrics.flight_distance_m);
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_Run)
    ->ArgName("video")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace cinechaser
BENCHMARK_MAIN();
