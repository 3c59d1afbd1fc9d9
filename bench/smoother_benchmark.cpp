// Smoother (paper §V) timing, side by side with the independent interior-point reference
// on the same QP (tests/smoothing/QpReference.h), and the objective gap between them.
//   Args: {N pieces, corridor half-width r_c [cm], method (0 active set, 1 AL)}
// Each benchmark cycles over kCases fixed-seed corridors; counters give the median / p90 of
// the thread CPU time per smooth() call and the median / max of its wall solve_ms, the largest
// relative objective gap to the reference, how many cases had active boxes, and the median /
// max number of Ceres subproblems per smooth() call.
#include <benchmark/benchmark.h>
#include <cinechaser/core/ProcessStats.h>
#include <cinechaser/smoothing/Smoother.h>

#include <algorithm>
#include <vector>

#include "QpReference.h"

namespace {

using namespace cinechaser;

constexpr int kCases = 16;

struct Prepared {
  std::vector<SmootherInput> inputs;
  std::vector<qpref::ReferenceQp> refs;
};

Prepared prepare(int N, double r_c) {
  Prepared p;
  const SmootherOptions o;
  for (int i = 0; i < kCases; ++i) {
    p.inputs.push_back(qpref::makeCorridorCase(N, r_c, 1000u + static_cast<unsigned>(i)));
    p.refs.push_back(qpref::buildReference(p.inputs.back(), o.K, 2, o.lambda, true));
  }
  return p;
}

SmootherOptions options(int method) {
  SmootherOptions o;
  o.max_speed = o.max_acceleration = 100;  // time the QP, not the limit handling
  o.method = method == 0 ? SmootherOptions::Method::kActiveSet
                         : SmootherOptions::Method::kAugmentedLagrangian;
  return o;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void BM_Smoother(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const double r_c = state.range(1) / 100.0;
  const Prepared p = prepare(N, r_c);
  const SmootherOptions o = options(static_cast<int>(state.range(2)));
  std::vector<double> ref_obj;
  int active_cases = 0;
  for (const auto& ref : p.refs) {
    const auto ip = qpref::solveInteriorPoint(ref);
    ref_obj.push_back(ref.objective(ip.x));
    active_cases += ip.active > 0;
  }
  std::vector<double> times, cpu;
  double gap = 0;
  int not_optimal = 0, fallbacks = 0;
  std::vector<double> subproblems;
  std::size_t i = 0;
  for (auto _ : state) {
    const double c0 = threadCpuSeconds();
    const SmootherResult r = smooth(p.inputs[i], o);
    cpu.push_back(threadCpuSeconds() - c0);
    benchmark::DoNotOptimize(r.objective);
    times.push_back(r.solve_ms);
    not_optimal += r.status != SmootherStatus::kOptimal;
    fallbacks += r.used_fallback;
    subproblems.push_back(r.outer_iterations);
    gap = std::max(gap, std::abs(r.objective - ref_obj[i]) / std::max(1.0, ref_obj[i]));
    i = (i + 1) % p.inputs.size();
  }
  state.counters["cpu_median_ms"] = 1e3 * quantile(cpu, 0.5);
  state.counters["cpu_p90_ms"] = 1e3 * quantile(cpu, 0.9);
  state.counters["wall_median_ms"] = quantile(times, 0.5);
  state.counters["wall_max_ms"] = quantile(times, 1.0);
  state.counters["max_rel_gap"] = gap;
  state.counters["active_cases"] = active_cases;
  state.counters["not_optimal"] = not_optimal;
  state.counters["fallbacks"] = fallbacks;
  state.counters["subproblems_median"] = quantile(subproblems, 0.5);
  state.counters["subproblems_max"] = quantile(subproblems, 1.0);
}

void BM_InteriorPointReference(benchmark::State& state) {
  const int N = static_cast<int>(state.range(0));
  const Prepared p = prepare(N, state.range(1) / 100.0);
  std::vector<double> cpu;
  std::size_t i = 0;
  for (auto _ : state) {
    const double c0 = threadCpuSeconds();
    const auto ip = qpref::solveInteriorPoint(p.refs[i]);
    benchmark::DoNotOptimize(ip.x.data());
    cpu.push_back(threadCpuSeconds() - c0);
    i = (i + 1) % p.refs.size();
  }
  state.counters["cpu_median_ms"] = 1e3 * quantile(cpu, 0.5);
}

BENCHMARK(BM_Smoother)
    ->ArgNames({"N", "rc_cm", "AL"})
    ->Args({4, 20, 0})
    ->Args({4, 1000, 0})
    ->Args({2, 20, 0})
    ->Args({8, 20, 0})
    ->Args({4, 20, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InteriorPointReference)
    ->ArgNames({"N", "rc_cm"})
    ->Args({4, 20})
    ->Args({4, 1000})
    ->Args({8, 20})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
