#include <cinechaser/simulation/RunRecord.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cinechaser {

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
      // Interval represented by sample i: until the next sample (last: the previous spacing).
      double dt = 0;
      if (i + 1 < S.size())
        dt = S[i + 1].t - S[i].t;
      else if (i > 0)
        dt = S[i].t - S[i - 1].t;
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
    m.target_mean_speed_mps = m.sim_duration_s > 0 ? target_path / m.sim_duration_s : 0;
    m.mean_visibility_m = psi_sum / S.size();
    m.mean_tracking_distance_m = dist_sum / S.size();
  }
  std::vector<double> tp, tpp, ts, tt;
  for (const auto& r : run.replans) {
    if (r.fallback != ReplanFallback::kNone) ++m.fallbacks;
    if (!r.replanned) continue;
    ++m.replans;
    if (!r.ok) ++m.replan_failures;
    if (r.new_prediction) tp.push_back(r.prediction_ms);
    tpp.push_back(r.preplanning_ms);
    ts.push_back(r.smoothing_ms);
    tt.push_back(r.total_ms);
  }
  m.timing_prediction_ms = timingStats(tp);
  m.timing_preplanning_ms = timingStats(tpp);
  m.timing_smoothing_ms = timingStats(ts);
  m.timing_total_ms = timingStats(tt);
  return m;
}

}  // namespace cinechaser
