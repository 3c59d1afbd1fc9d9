// One receding-horizon replan (prediction + preplan + smoothing) of the chase pipeline on the
// default city, at the paper's parameters, along the short test route (tests/data).
//   build/bench/pipeline_benchmark --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/Simulator.h>
#include "ChaseStart.h"

#include <memory>

namespace cinechaser {
namespace {

const Scenario& scenario() {
  static const Scenario sc =
      loadScenario(std::string(CINECHASER_SOURCE_DIR) + "/tests/data/short_city.ini");
  return sc;
}

// Each iteration advances the chase by one replan period (observations at 10 Hz), so that
// successive iterations are the replans of a real run; only step() with a replan is timed.
void BM_PipelineReplan(benchmark::State& state) {
  const Scenario& sc = scenario();
  const Timestamp t0 = timestampFromSeconds(1.0e9);
  const double period = sc.chase.pipeline.replan_period;
  std::unique_ptr<ChasePipeline> p;
  double t = 0;
  auto restart = [&] { p = startChase(sc, *sc.collision, *sc.visibility, t0, t); };
  restart();
  std::size_t replans = 0, adopted = 0;
  for (auto _ : state) {
    state.PauseTiming();
    if (t + period > sc.target.endTime()) restart();
    const double t_next = t + period;
    for (double to = t + 0.1; to <= t_next + 1e-9; to += 0.1)
      p->addObservation({addSeconds(t0, to), sc.target.position(to)});
    t = t_next;
    state.ResumeTiming();
    const StepReport r = p->step(addSeconds(t0, t));
    benchmark::DoNotOptimize(r.adopted);
    replans += r.replanned;
    adopted += r.adopted;
  }
  state.counters["replans"] = static_cast<double>(replans);
  state.counters["adopted"] = static_cast<double>(adopted);
}
BENCHMARK(BM_PipelineReplan)->Unit(benchmark::kMillisecond)->Iterations(150);

}  // namespace
}  // namespace cinechaser

BENCHMARK_MAIN();
