// computeMetrics on a small record whose every metric is worked out by hand.
#include <cinechaser/simulation/RunRecord.h>
#include <gtest/gtest.h>

#include <cmath>

namespace cinechaser {
namespace {

constexpr double kTol = 1e-12;

RunSample sample(double t, mrpt::math::TPoint3D target, mrpt::math::TPoint3D chaser, double psi,
                 double phi, bool los, bool fov) {
  RunSample s;
  s.t = t;
  s.target = target;
  s.aim = {target.x, target.y, target.z + 1};
  s.chaser = chaser;
  s.psi = psi;
  s.phi_chaser = phi;
  s.line_of_sight_free = los;
  s.in_fov = fov;
  return s;
}

ReplanRecord replan(bool replanned, bool ok, bool fallback, bool new_prediction, double pred,
                    double pre, double sm, double total) {
  ReplanRecord r;
  r.replanned = replanned;
  r.ok = ok;
  r.fallback = fallback ? ReplanFallback::kKeepLastPlan : ReplanFallback::kNone;
  r.new_prediction = new_prediction;
  r.prediction_ms = pred;
  r.preplanning_ms = pre;
  r.smoothing_ms = sm;
  r.total_ms = total;
  return r;
}

// Five samples at uneven times (each stands for the interval to the next; the last for the
// spacing before it: 0.1, 0.2, 0.3, 0.4, 0.4 s) and four records: three replans that ran
// (one failed, with a fallback) and one fallback engaged between replans.
RunRecord handRecord() {
  RunRecord run;
  run.samples = {
      sample(0.0, {0, 0, 0}, {0, 0, 1}, 1.0, 0.5, true, true),
      sample(0.1, {1, 0, 0}, {3, 4, 1}, 0.0, -0.1, false, true),
      sample(0.3, {1, 0, 0}, {3, 4, 1}, 0.0, -0.2, false, false),
      sample(0.6, {1, 2, 0}, {3, 4, 3}, 0.5, 0.3, true, true),
      sample(1.0, {1, 2, 0}, {3, 4, 3}, 0.0, -0.05, false, true),
  };
  run.replans = {
      replan(true, true, false, true, 1, 2, 3, 6),
      replan(true, false, true, false, 0, 4, 0, 5),
      replan(false, false, true, false, 0, 0, 0, 0),
      replan(true, true, false, true, 3, 6, 1, 10),
  };
  return run;
}

TEST(ComputeMetrics, MatchesHandComputedValues) {
  const RunMetrics m = computeMetrics(handRecord());
  EXPECT_NEAR(m.sim_duration_s, 1.0, kTol);
  EXPECT_NEAR(m.occlusion_duration_s, 0.2 + 0.3 + 0.4, kTol);  // samples 1, 2 and 4
  EXPECT_NEAR(m.out_of_fov_duration_s, 0.3, kTol);             // sample 2
  EXPECT_NEAR(m.mean_visibility_m, (1.0 + 0.5) / 5, kTol);
  EXPECT_NEAR(m.flight_distance_m, 5.0 + 2.0, kTol);  // (0,0,1)->(3,4,1)->(3,4,3)
  EXPECT_NEAR(m.target_mean_speed_mps, (1.0 + 2.0) / 1.0, kTol);
  EXPECT_NEAR(m.mean_tracking_distance_m, (0 + 2 * std::sqrt(20.0) + 2 * std::sqrt(12.0)) / 5,
              kTol);
  EXPECT_NEAR(m.min_clearance_m, -0.2, kTol);
  EXPECT_EQ(m.collisions, 2);  // samples 1-2, then sample 4
  EXPECT_EQ(m.replans, 3);     // the fallback between replans is not a replan
  EXPECT_EQ(m.replan_failures, 1);
  EXPECT_EQ(m.fallbacks, 2);
  // Timings over the replans that ran; prediction only where one was computed.
  EXPECT_NEAR(m.timing_prediction_ms.median, 2.0, kTol);
  EXPECT_NEAR(m.timing_prediction_ms.p95, 1 + 0.95 * 2, kTol);
  EXPECT_NEAR(m.timing_prediction_ms.max, 3.0, kTol);
  EXPECT_NEAR(m.timing_preplanning_ms.median, 4.0, kTol);
  EXPECT_NEAR(m.timing_preplanning_ms.p95, 4 + 0.9 * 2, kTol);
  EXPECT_NEAR(m.timing_smoothing_ms.median, 1.0, kTol);
  EXPECT_NEAR(m.timing_total_ms.median, 6.0, kTol);
  EXPECT_NEAR(m.timing_total_ms.p95, 6 + 0.9 * 4, kTol);
  EXPECT_NEAR(m.timing_total_ms.max, 10.0, kTol);
}

TEST(ComputeMetrics, FootageMetricsMatchHandComputedValues) {
  // Four samples 1 s apart: in frame, out, out, in; the chaser at (t^3, 0, 1) over a target at
  // the origin (jerk 6), turning its yaw 0.1, 0.2, 0.3 rad per second.
  RunRecord run;
  const double err[4] = {0.1, 0.2, 0.3, 0.4}, yaw[4] = {0, 0.1, 0.3, 0.6};
  const bool fov[4] = {true, false, false, true};
  for (int i = 0; i < 4; ++i) {
    RunSample x = sample(i, {0, 0, 0}, {std::pow(i, 3.0), 0, 1}, 1, 1, true, fov[i]);
    x.framing_error = err[i];
    x.yaw = yaw[i];
    run.samples.push_back(x);
  }
  const double deg = 180 / M_PI;
  RunMetrics m = computeMetrics(run);
  EXPECT_NEAR(m.in_frame_fraction, 0.5, kTol);  // 2 of the 4 intervals of 1 s
  EXPECT_NEAR(m.max_out_of_frame_s, 2.0, kTol);
  EXPECT_NEAR(m.framing_error_mean_deg, 0.25 * deg, 1e-9);
  EXPECT_NEAR(m.framing_error_p95_deg, (0.3 + 0.85 * 0.1) * deg, 1e-9);
  EXPECT_NEAR(m.view_rate_mean_dps, 0.2 * deg, 1e-9);
  EXPECT_NEAR(m.view_rate_p95_dps, (0.2 + 0.9 * 0.1) * deg, 1e-9);
  EXPECT_NEAR(m.camera_jerk_mean, 6.0, 1e-9);
  EXPECT_NEAR(m.camera_jerk_p95, 6.0, 1e-9);
  EXPECT_EQ(m.loops_around_target, 0);
  EXPECT_EQ(m.side_switches, 0);  // the target does not move: no heading, no side

  // A target moving +x at 1 m/s; the chaser 2 m from it, its bearing turning 45 deg per second
  // from 90 deg (left) to 630 deg: left, behind... right, ahead, left, ..., right. That is one
  // full loop (at 450 deg) and three side switches (at 225, 405 and 585 deg).
  run.samples.clear();
  for (int i = 0; i <= 12; ++i) {
    const double b = (90.0 + 45.0 * i) / deg;
    run.samples.push_back(
        sample(i, {1.0 * i, 0, 0}, {i + 2 * std::cos(b), 2 * std::sin(b), 1}, 1, 1, true, true));
  }
  ReplanRecord a, b;
  b.recovery_started = true;
  run.replans = {a, b, a};
  m = computeMetrics(run);
  EXPECT_EQ(m.loops_around_target, 1);
  EXPECT_EQ(m.side_switches, 3);
  EXPECT_EQ(m.recovery_events, 1);
  EXPECT_NEAR(m.in_frame_fraction, 1.0, kTol);
  EXPECT_NEAR(m.target_path_m, 12.0, 1e-9);
}

TEST(ComputeMetrics, EmptyRecordHasUnknownNotZeroClearance) {
  const RunMetrics m = computeMetrics(RunRecord{});
  EXPECT_TRUE(std::isnan(m.min_clearance_m));
  EXPECT_TRUE(std::isnan(m.mean_visibility_m));
  EXPECT_EQ(m.replans, 0);
  EXPECT_EQ(m.collisions, 0);
}

TEST(TimingStats, QuantilesInterpolateBetweenSortedValues) {
  const TimingStats s = timingStats({4, 1, 3, 2});
  EXPECT_NEAR(s.median, 2.5, kTol);
  EXPECT_NEAR(s.p95, 3 + 0.85 * 1, kTol);
  EXPECT_NEAR(s.p99, 3 + 0.97 * 1, kTol);
  EXPECT_NEAR(s.max, 4, kTol);
}

TEST(TimingStats, P99OfAHundredAndOneValuesIsTheNinetyNinthRank) {
  std::vector<double> v;
  for (int i = 100; i >= 0; --i) v.push_back(i * 0.5);  // 0, 0.5, ..., 50, unsorted
  const TimingStats s = timingStats(v);
  EXPECT_NEAR(s.median, 25, kTol);
  EXPECT_NEAR(s.p95, 47.5, kTol);
  EXPECT_NEAR(s.p99, 49.5, kTol);
  EXPECT_NEAR(s.max, 50, kTol);
}

TEST(ComputeMetrics, MapCycleTimesAreOverTheScans) {
  RunRecord run;
  for (int i = 1; i <= 5; ++i) {
    ScanRecord sc;
    sc.update_ms = i;
    sc.update_cpu_ms = 0.5 * i;
    sc.cycle_ms = 10.0 * i;
    sc.cycle_cpu_ms = 2.0 * i;
    run.scans.push_back(sc);
  }
  const RunMetrics m = computeMetrics(run);
  EXPECT_EQ(m.map_scans, 5);
  EXPECT_NEAR(m.timing_map_update_ms.median, 3, kTol);
  EXPECT_NEAR(m.timing_map_update_cpu_ms.median, 1.5, kTol);
  EXPECT_NEAR(m.timing_map_cycle_ms.median, 30, kTol);
  EXPECT_NEAR(m.timing_map_cycle_ms.p99, 40 + 0.96 * 10, kTol);
  EXPECT_NEAR(m.timing_map_cycle_cpu_ms.p95, 8 + 0.8 * 2, kTol);
  EXPECT_NEAR(m.timing_map_cycle_cpu_ms.max, 10, kTol);
}

}  // namespace
}  // namespace cinechaser
