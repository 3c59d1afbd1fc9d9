// The cost of the footage against the run it films, on the default scenario (config/default.ini,
// what scripts/run runs): one onboard frame at several sizes, a whole run written without video,
// and the same run with the onboard video at 320 x 240 and 10 fps. The ratio of the last two is the
// slowdown that the video adds to a run. Times are wall and process CPU (the renderer uses a
// thread per core).
//   build/bench/footage_benchmark --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <cinechaser/report/ChaseRun.h>
#include <cinechaser/report/OnboardView.h>
#include <cinechaser/simulation/Scenario.h>

#include <filesystem>

namespace cinechaser {
namespace {

const Scenario& scenario(bool video) {
  // [output] of config/default.ini is replaced by the benchmark's own choice.
  const auto load = [](const char* mode) {
    return loadScenario(
        std::string(CINECHASER_SOURCE_DIR) + "/config/default.ini",
        {std::string("output.video=") + mode, "output.scene3d=false", "output.video_width=320",
         "output.video_height=240", "output.video_fps=10", "simulation.progress=false"});
  };
  static const Scenario without = load("off"), with = load("onboard");
  return video ? with : without;
}

// One frame from the poses of a recorded run (the first 30 s of the default one), cycling.
void BM_OnboardFrame(benchmark::State& state) {
  const Scenario& sc = scenario(false);
  static const RunRecord run = [&] {
    Scenario s = sc;
    s.simulation.duration = 30;
    return simulate(s);
  }();
  const OnboardWorld world{sc.visibility.get(), groundHeight(sc.collision_grid)};
  OnboardViewOptions view;
  view.width = static_cast<int>(state.range(0));
  view.height = view.width * 3 / 4;
  std::size_t i = 0;
  for (auto _ : state) {
    const RunSample& s = run.samples[i];
    i = (i + 20) % run.samples.size();
    const OnboardFrame fr = renderOnboardView(world, s, cameraPoseAt(s), sc.chase.camera, view);
    benchmark::DoNotOptimize(fr.image.data);
  }
  state.counters["rays"] = benchmark::Counter(static_cast<double>(view.width) * view.height,
                                              benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_OnboardFrame)
    ->Arg(160)
    ->Arg(320)
    ->Arg(640)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// A whole run, simulated and written (runScenario), without video (0) and with the onboard video
// at 320 x 240, 10 fps (1).
void BM_Run(benchmark::State& state) {
  const Scenario& sc = scenario(state.range(0) != 0);
  const std::string out =
      (std::filesystem::temp_directory_path() / "cinechaser_footage_benchmark").string();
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
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace cinechaser
BENCHMARK_MAIN();
