// One prediction (paper §III) at the Table II defaults: Ceres vs the paper's covariant update
// (eq. 3) on the same cost, side by side. Args: {scene, solver}.
//   scene 0: straight line to g, no obstacle near (3D)
//   scene 1: a pillar across the straight line to g (planar)
//   scene 2: the same pillar, full 3D
//   scene 3: a pillar 0.3 m beside the line, inside the CHOMP band (planar)
//   scene 4: as scene 0 with observation noise (sigma 0.05 m, fixed seed)
//   solver 0: Ceres (defaults); 1: covariant at its default cap (300 iterations);
//   2: covariant capped at 100 iterations; 3: covariant capped at 3000 iterations.
#include <benchmark/benchmark.h>
#include <cinechaser/prediction/Prediction.h>

#include <memory>
#include <random>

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
  std::vector<cinechaser::test::Box> boxes;
  if (scene == 1 || scene == 2) boxes.push_back({{5, 3.6, -1}, {6, 5.6, 3}});
  if (scene == 3) boxes.push_back({{5, 4.3, -1}, {6, 5.3, 3}});
  s.esdf = std::make_unique<Esdf>(cinechaser::test::makeWorld({0, 0, 0}, {12, 8, 2}, 0.1, boxes));
  const cinechaser::Timestamp t0 = cinechaser::timestampFromSeconds(1000.0);
  s.input.observations = cinechaser::test::lineObservations(t0, {0.5, 4, 1}, {0.5, 0, 0}, 31, 0.1);
  if (scene == 4) {
    std::mt19937 rng(11);
    std::normal_distribution<double> noise(0.0, 0.05);
    for (auto& o : s.input.observations) o.position += TPoint3D(noise(rng), noise(rng), noise(rng));
  }
  s.input.via_points = {{10, 4, 1}};
  s.input.esdf = s.esdf.get();
  s.input.t = s.input.observations.back().stamp;
  s.options.planar = scene == 1 || scene == 3;
  s.options.solver =
      solver == 0 ? cinechaser::PredictionSolver::kCeres : cinechaser::PredictionSolver::kCovariant;
  if (solver == 2) s.options.covariant_max_iterations = 100;
  if (solver == 3) {
    s.options.covariant_max_iterations = 3000;
    s.options.max_solve_time = 1.0;
  }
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
  state.SetLabel(
      std::string(cinechaser::toString(s.options.solver)) +
      (state.range(1) > 0 ? "/" + std::to_string(s.options.covariant_max_iterations) : "") + " " +
      cinechaser::toString(r.status));
}
BENCHMARK(BM_Predict)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1, 2, 3}})
    ->ArgNames({"scene", "solver"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
