#include <cinechaser/core/CameraModel.h>
#include <cinechaser/simulation/RunRecord.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cinechaser {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kSideMin = 30.0 * M_PI / 180, kSideMax = 150.0 * M_PI / 180;
constexpr double kMovingSpeed = 0.1;  // [m/s] the target's heading is defined above this

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

/// [s] interval represented by sample i: until the next sample (last: the previous spacing).
double sampleInterval(const std::vector<RunSample>& S, std::size_t i) {
  if (i + 1 < S.size()) return S[i + 1].t - S[i].t;
  return i > 0 ? S[i].t - S[i - 1].t : 0.0;
}

/// The footage metrics of a run with at least one sample.
void footageMetrics(const std::vector<RunSample>& S, RunMetrics& m) {
  std::vector<double> err, rate, jerk;
  double in_frame = 0, total = 0, out_run = 0;
  for (std::size_t i = 0; i < S.size(); ++i) {
    const double dt = sampleInterval(S, i);
    total += dt;
    if (S[i].in_fov) {
      in_frame += dt;
      out_run = 0;
    } else {
      out_run += dt;
      m.max_out_of_frame_s = std::max(m.max_out_of_frame_s, out_run);
    }
    err.push_back(S[i].framing_error * kRadToDeg);
    if (i > 0 && S[i].t > S[i - 1].t) {
      const double a = angleBetween(opticalAxis(S[i - 1].yaw, S[i - 1].pitch),
                                    opticalAxis(S[i].yaw, S[i].pitch));
      rate.push_back(a * kRadToDeg / (S[i].t - S[i - 1].t));
    }
    if (i >= 3) {
      const double h = (S[i].t - S[i - 3].t) / 3;
      if (h > 0) {
        const auto d3 =
            S[i].chaser - S[i - 1].chaser * 3.0 + S[i - 2].chaser * 3.0 - S[i - 3].chaser;
        jerk.push_back(d3.norm() / (h * h * h));
      }
    }
  }
  m.in_frame_fraction = total > 0 ? in_frame / total : (S.front().in_fov ? 1.0 : 0.0);
  m.framing_error_mean_deg = mean(err);
  m.framing_error_p95_deg = timingStats(err).p95;
  m.view_rate_mean_dps = mean(rate);
  m.view_rate_p95_dps = timingStats(rate).p95;
  m.camera_jerk_mean = mean(jerk);
  m.camera_jerk_p95 = timingStats(jerk).p95;
  // Loops: the unwrapped bearing of the chaser around the target.
  double theta = 0, ref = 0;
  bool have = false;
  double prev = 0;
  int side = 0;
  for (std::size_t i = 0; i < S.size(); ++i) {
    const double dx = S[i].chaser.x - S[i].target.x, dy = S[i].chaser.y - S[i].target.y;
    if (std::hypot(dx, dy) < 1e-9) continue;
    const double b = std::atan2(dy, dx);
    if (have) {
      theta += std::remainder(b - prev, 2 * M_PI);
      if (std::abs(theta - ref) >= 2 * M_PI) ++m.loops_around_target, ref = theta;
    }
    prev = b;
    have = true;
    if (i == 0) continue;
    const double vx = S[i].target.x - S[i - 1].target.x, vy = S[i].target.y - S[i - 1].target.y;
    const double dt = S[i].t - S[i - 1].t;
    if (!(dt > 0) || std::hypot(vx, vy) < kMovingSpeed * dt) continue;
    const double rel = std::remainder(b - std::atan2(vy, vx), 2 * M_PI);
    const int now = rel >= kSideMin && rel <= kSideMax     ? 1
                    : -rel >= kSideMin && -rel <= kSideMax ? -1
                                                           : 0;
    if (now != 0 && side != 0 && now != side) ++m.side_switches;
    if (now != 0) side = now;
  }
}

}  // namespace

TimingStats timingStats(std::vector<double> v) {
  TimingStats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto quantile = [&](double q) {
    const double pos = q * (v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(i + 1, v.size() - 1);
    return v[i] + (pos - i) * (v[j] - v[i]);
  };
  s.median = quantile(0.5);
  s.p95 = quantile(0.95);
  s.p99 = quantile(0.99);
  s.max = v.back();
  return s;
}

RunMetrics computeMetrics(const RunRecord& run) {
  RunMetrics m;
  const auto& S = run.samples;
  if (S.empty()) {
    m.min_clearance_m = std::numeric_limits<double>::quiet_NaN();  // no samples: unknown, not 0
    m.mean_visibility_m = m.mean_tracking_distance_m = std::numeric_limits<double>::quiet_NaN();
  } else {
    m.min_clearance_m = std::numeric_limits<double>::infinity();
    double target_path = 0, psi_sum = 0, dist_sum = 0;
    bool in_collision = false;
    for (std::size_t i = 0; i < S.size(); ++i) {
      const double dt = sampleInterval(S, i);
      if (!S[i].line_of_sight_free) m.occlusion_duration_s += dt;
      if (!S[i].in_fov) m.out_of_fov_duration_s += dt;
      psi_sum += S[i].psi;
      dist_sum += (S[i].chaser - S[i].aim).norm();
      m.min_clearance_m = std::min(m.min_clearance_m, S[i].phi_chaser);
      const bool coll = S[i].phi_chaser <= 0;
      if (coll && !in_collision) ++m.collisions;
      in_collision = coll;
      if (i > 0) {
        m.flight_distance_m += (S[i].chaser - S[i - 1].chaser).norm();
        target_path += (S[i].target - S[i - 1].target).norm();
      }
    }
    m.sim_duration_s = S.back().t - S.front().t;
    m.target_path_m = target_path;
    m.target_mean_speed_mps = m.sim_duration_s > 0 ? target_path / m.sim_duration_s : 0;
    m.mean_visibility_m = psi_sum / S.size();
    m.mean_tracking_distance_m = dist_sum / S.size();
    footageMetrics(S, m);
  }
  std::vector<double> tp, tpp, ts, tt;
  for (const auto& r : run.replans) {
    if (r.fallback != ReplanFallback::kNone) ++m.fallbacks;
    if (r.recovery_started) ++m.recovery_events;
    if (!r.replanned) continue;
    ++m.replans;
    if (!r.ok) ++m.replan_failures;
    if (r.preplan_budget_limited) {
      ++m.preplans_budget_limited;
      m.preplan_relative_gap_max = std::max(m.preplan_relative_gap_max, r.preplan_relative_gap);
    }
    if (r.new_prediction) tp.push_back(r.prediction_ms);
    tpp.push_back(r.preplanning_ms);
    ts.push_back(r.smoothing_ms);
    tt.push_back(r.total_ms);
  }
  m.timing_prediction_ms = timingStats(tp);
  m.timing_preplanning_ms = timingStats(tpp);
  m.timing_smoothing_ms = timingStats(ts);
  m.timing_total_ms = timingStats(tt);
  std::vector<double> tu, tuc, tc, tcc;
  for (const auto& sc : run.scans) {
    tu.push_back(sc.update_ms);
    tuc.push_back(sc.update_cpu_ms);
    tc.push_back(sc.cycle_ms);
    tcc.push_back(sc.cycle_cpu_ms);
  }
  m.map_scans = static_cast<int>(run.scans.size());
  m.timing_map_update_ms = timingStats(tu);
  m.timing_map_update_cpu_ms = timingStats(tuc);
  m.timing_map_cycle_ms = timingStats(tc);
  m.timing_map_cycle_cpu_ms = timingStats(tcc);
  m.envelope_seen_fraction = run.envelope_seen_fraction;
  return m;
}

}  // namespace cinechaser
