#pragma once
// A synthetic run record with known metrics, for the tests of what reads or writes run records.
#include <cinechaser/simulation/RunRecord.h>

#include <cmath>

namespace cinechaser::testing {

/// A run of `n` samples at 10 Hz: the target moves along +x at 0.5 m/s, the chaser 2 m behind
/// (-x) and 1.5 m up; samples 10..14 are occluded, 20..22 out of the FOV; one replan per 5
/// samples with 6 planned points, 4 viewpoints and 5 predicted points; one observation per
/// 2 samples.
inline RunRecord syntheticRun(int n = 50) {
  RunRecord run;
  run.name = "synthetic";
  run.start = timestampFromSeconds(1.7e9);
  run.via_points = {{2, 0, 0}, {4, 1, 0}};
  for (int i = 0; i < n; ++i) {
    RunSample s;
    s.t = 0.1 * i;
    s.target = {0.5 * s.t, 0, 0};
    s.aim = {s.target.x, 0, 0.5};
    s.chaser = {s.target.x - 2, 0.2, 1.5};
    s.yaw = 0.01 * i;
    s.line_of_sight_free = !(i >= 10 && i < 15);
    s.psi = s.line_of_sight_free ? 0.8 : 0;
    s.phi_chaser = 1.0 + 0.01 * i;
    s.phi_target = 0.5;
    s.in_fov = !(i >= 20 && i < 23);
    s.observed = i % 2 == 0;
    run.samples.push_back(s);
    if (i % 2 == 0) run.observations.push_back({addSeconds(run.start, s.t), s.target});
    if (i % 5 == 0) {
      ReplanRecord r;
      r.t = s.t;
      r.ok = i != 25;
      r.fallback = i == 25 ? ReplanFallback::kKeepLastPlan : ReplanFallback::kNone;
      r.status = r.ok ? ReplanStatus::kOk : ReplanStatus::kInjectedFault;
      r.message = r.ok ? "" : "injected fault, \"stale\"; fallback: keep_last_plan";
      r.new_prediction = i % 10 == 0;
      r.prediction_ms = 0.4;
      r.preplanning_ms = 2 + 0.1 * i;
      r.smoothing_ms = 1;
      r.total_ms = r.prediction_ms + r.preplanning_ms + r.smoothing_ms;
      for (int k = 0; k < 6; ++k) r.planned.push_back({s.chaser.x + 0.2 * k, 0.2, 1.5});
      for (int k = 0; k < 4; ++k) r.viewpoints.push_back({s.chaser.x + 0.5 * k, 0.2, 1.5});
      for (int k = 0; k < 5; ++k) r.predicted_target.push_back({s.target.x + 0.3 * k, 0, 0.5});
      run.replans.push_back(r);
    }
  }
  return run;
}

}  // namespace cinechaser::testing
