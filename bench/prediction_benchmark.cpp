// One prediction (paper §III) at the Table II defaults: Ceres vs the paper's covariant update
// (eq. 3) on the same cost, side by side. Args: {scene, solver}; scene 0 = free line,
// 1 = pillar off the line (planar), 2 = the same in 3D; solver 0 = ceres, 1 = covariant.
#include <benchmark/benchmark.h>
#include <cinechaser/prediction/Prediction.h>

#include <memory>

#include "TestWorld.h"

namespace {

using cinechaser::Esdf;
using cinechaser::PredictionInput;
using cinechaser::PredictionOptions;
using cinechaser::PredictionResult;
using mrpt::math::TPoint3D;

struct Scene {
  std::unique_ptr<Esdf> esdf;
  PredictionInput input;
  PredictionOptions options;
};

Scene makeScene(int scene, int solver) {
  Scene s;
  const bool pillar = scene >= 1;
  std::vector<cinechaser::test::Box> boxes;
  if (pillar) boxes.push_back({{5, 3.6, -1}, {6, 5.6, 3}});
  s.esdf = std::make_unique<Esdf>(cinechaser::test::makeWorld({0, 0, 0}, {12, 8, 2}, 0.1, boxes));
  const cinechaser::Timestamp t0 = cinechaser::timestampFromSeconds(1000.0);
  s.input.observations = cinechaser::test::lineObservations(t0, {0.5, 4, 1}, {0.5, 0, 0}, 31, 0.1);
  s.input.via_points = {{10, 4, 1}};
  s.input.esdf = s.esdf.get();
  s.input.t = s.input.observations.back().stamp;
  s.options.planar = scene == 1;
  s.options.solver = solver == 0 ? "ceres" : "covariant";
  return s;
}

void BM_Predict(benchmark::State& state) {
  const Scene s = makeScene(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  PredictionResult r;
  for (auto _ : state) {
    r = cinechaser::predictTarget(s.input, s.options);
    benchmark::DoNotOptimize(r.path.data());
  }
  state.counters["cost"] = r.cost.total();
  state.counters["iters"] = r.iterations;
  state.counters["converged"] = r.converged;
  state.counters["points"] = static_cast<double>(r.path.size());
  state.SetLabel(std::string(s.options.solver) + " " + cinechaser::toString(r.status));
}
BENCHMARK(BM_Predict)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->ArgNames({"scene", "solver"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
