#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/report/RunOutputs.h>

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include <cinechaser/io/TextFormat.h>

namespace cinechaser {
namespace {

using textformat::formatDouble;

/// A metric as (flat key, value, unit, Markdown label); one list drives every format.
struct MetricField {
  std::string key;
  double value;
  std::string unit;
  std::string label;
  bool integer = false;
};

std::vector<MetricField> scalarFields(const RunMetrics& m) {
  return {
      {"target_mean_speed_mps", m.target_mean_speed_mps, "m/s", "target mean speed"},
      {"mean_visibility_m", m.mean_visibility_m, "m", "mean visibility ψ(x_c; x_p)"},
      {"occlusion_duration_s", m.occlusion_duration_s, "s", "occlusion (line of sight blocked)"},
      {"out_of_fov_duration_s", m.out_of_fov_duration_s, "s", "target outside the field of view"},
      {"flight_distance_m", m.flight_distance_m, "m", "flight distance"},
      {"target_path_m", m.target_path_m, "m", "target path length"},
      {"min_clearance_m", m.min_clearance_m, "m", "min clearance φ(x_c)"},
      {"collisions", static_cast<double>(m.collisions), "", "collisions (episodes)", true},
      {"mean_tracking_distance_m", m.mean_tracking_distance_m, "m", "mean tracking distance"},
      {"replans", static_cast<double>(m.replans), "", "replans", true},
      {"replan_failures", static_cast<double>(m.replan_failures), "", "replan failures", true},
      {"fallbacks", static_cast<double>(m.fallbacks), "", "fallbacks", true},
      {"sim_duration_s", m.sim_duration_s, "s", "duration"},
      {"in_frame_fraction", m.in_frame_fraction, "", "time with the aim point in the image"},
      {"max_out_of_frame_s", m.max_out_of_frame_s, "s", "longest time out of the image"},
      {"framing_error_mean_deg", m.framing_error_mean_deg, "deg", "framing error, mean"},
      {"framing_error_p95_deg", m.framing_error_p95_deg, "deg", "framing error, p95"},
      {"view_rate_mean_dps", m.view_rate_mean_dps, "deg/s", "view direction rate, mean"},
      {"view_rate_p95_dps", m.view_rate_p95_dps, "deg/s", "view direction rate, p95"},
      {"camera_jerk_mean", m.camera_jerk_mean, "m/s^3", "camera jerk, mean"},
      {"camera_jerk_p95", m.camera_jerk_p95, "m/s^3", "camera jerk, p95"},
      {"loops_around_target", static_cast<double>(m.loops_around_target), "",
       "loops around the target", true},
      {"side_switches", static_cast<double>(m.side_switches), "", "side switches", true},
      {"recovery_events", static_cast<double>(m.recovery_events), "", "recovery events", true},
      {"map_scans", static_cast<double>(m.map_scans), "", "depth scans mapped (online map)", true},
      {"envelope_seen_fraction", m.envelope_seen_fraction, "",
       "flight envelope seen or known (online map)"},
  };
}

std::vector<std::pair<std::string, const TimingStats*>> timingFields(const RunMetrics& m) {
  return {{"prediction", &m.timing_prediction_ms}, {"preplanning", &m.timing_preplanning_ms},
          {"smoothing", &m.timing_smoothing_ms},   {"total", &m.timing_total_ms},
          {"map_update", &m.timing_map_update_ms}, {"map_update_cpu", &m.timing_map_update_cpu_ms},
          {"map_cycle", &m.timing_map_cycle_ms},   {"map_cycle_cpu", &m.timing_map_cycle_cpu_ms}};
}

std::string jsonNumber(double v) { return std::isfinite(v) ? formatDouble(v) : "null"; }

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      static const char* kHex = "0123456789abcdef";
      out += "\\u00";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

std::string b01(bool b) { return b ? "1" : "0"; }

std::string pointCols(const std::string& name) { return name + "_x," + name + "_y," + name + "_z"; }

std::string pointVals(const mrpt::math::TPoint3D& p) {
  return formatDouble(p.x) + "," + formatDouble(p.y) + "," + formatDouble(p.z);
}

}  // namespace

std::string metricsJsonText(const RunMetrics& m, const std::string& run_name,
                            const RunVerdict* verdict) {
  std::string s = "{\n  \"run\": " + jsonString(run_name);
  if (verdict) {
    s +=
        ",\n  \"verdict\": " + jsonString(toString(verdict->level)) + ",\n  \"verdict_reasons\": [";
    for (std::size_t i = 0; i < verdict->reasons.size(); ++i)
      s += (i == 0 ? "" : ", ") + jsonString(verdict->reasons[i]);
    s += "]";
  }
  for (const auto& f : scalarFields(m))
    s += ",\n  " + jsonString(f.key) + ": " + jsonNumber(f.value);
  s += ",\n  \"timing_ms\": {";
  bool first = true;
  for (const auto& [phase, t] : timingFields(m)) {
    s += first ? "\n" : ",\n";
    first = false;
    s += "    " + jsonString(phase) + ": {\"median\": " + jsonNumber(t->median) +
         ", \"p95\": " + jsonNumber(t->p95) + ", \"p99\": " + jsonNumber(t->p99) +
         ", \"max\": " + jsonNumber(t->max) + "}";
  }
  s += "\n  }\n}\n";
  return s;
}

std::string metricsCsvText(const RunMetrics& m, const std::string& run_name,
                           const RunVerdict* verdict) {
  std::string head = "run", row = textformat::csvField(run_name);
  if (verdict) {
    std::string reasons;
    for (std::size_t i = 0; i < verdict->reasons.size(); ++i)
      reasons += (i == 0 ? "" : "; ") + verdict->reasons[i];
    head += ",verdict,verdict_reasons";
    row +=
        "," + textformat::csvField(toString(verdict->level)) + "," + textformat::csvField(reasons);
  }
  for (const auto& f : scalarFields(m)) {
    head += "," + f.key;
    row += "," + formatDouble(f.value);
  }
  for (const auto& [phase, t] : timingFields(m)) {
    for (const auto& [stat, v] : {std::pair<const char*, double>{"median", t->median},
                                  {"p95", t->p95},
                                  {"p99", t->p99},
                                  {"max", t->max}}) {
      head += ",timing_ms_" + phase + "_" + stat;
      row += "," + formatDouble(v);
    }
  }
  return head + "\n" + row + "\n";
}

std::string metricsMarkdownText(const RunMetrics& m, const std::string& run_name,
                                const RunVerdict* verdict) {
  std::string s = "Metrics of run `" + run_name + "`\n\n";
  if (verdict) s += "Verdict: " + verdict->summary() + "\n\n";
  s += "| metric | value | unit |\n|---|---:|---|\n";
  for (const auto& f : scalarFields(m)) {
    const std::string v = f.integer ? formatDouble(f.value) : textformat::formatFixed(f.value, 3);
    s += "| " + f.label + " | " + v + " | " + f.unit + " |\n";
  }
  for (const auto& [phase, t] : timingFields(m)) {
    s += "| time, " + phase + " (median / p95 / p99 / max) | " +
         textformat::formatFixed(t->median, 2) + " / " + textformat::formatFixed(t->p95, 2) +
         " / " + textformat::formatFixed(t->p99, 2) + " / " + textformat::formatFixed(t->max, 2) +
         " | ms |\n";
  }
  return s;
}

std::string samplesCsvText(const RunRecord& run) {
  std::string s =
      "t," + pointCols("target") + "," + pointCols("aim") + "," + pointCols("chaser") +
      ",yaw,pitch,framing_error,psi,phi_chaser,phi_target,line_of_sight_free,in_fov,observed\n";
  for (const auto& x : run.samples) {
    s += formatDouble(x.t) + "," + pointVals(x.target) + "," + pointVals(x.aim) + "," +
         pointVals(x.chaser) + "," + formatDouble(x.yaw) + "," + formatDouble(x.pitch) + "," +
         formatDouble(x.framing_error) + "," + formatDouble(x.psi) + "," +
         formatDouble(x.phi_chaser) + "," + formatDouble(x.phi_target) + "," +
         b01(x.line_of_sight_free) + "," + b01(x.in_fov) + "," + b01(x.observed) + "\n";
  }
  return s;
}

std::string replansCsvText(const RunRecord& run) {
  std::string s =
      "t,status,replanned,ok,fallback,new_prediction,prediction_ms,preplanning_ms,smoothing_ms,"
      "total_ms,preplan_budget_limited,preplan_gap,preplan_relative_gap,"
      "planned_points,viewpoints,predicted_points,message\n";
  for (const auto& r : run.replans) {
    s += formatDouble(r.t) + "," + textformat::csvField(toString(r.status)) + "," +
         b01(r.replanned) + "," + b01(r.ok) + "," + textformat::csvField(toString(r.fallback)) +
         "," + b01(r.new_prediction) + "," + formatDouble(r.prediction_ms) + "," +
         formatDouble(r.preplanning_ms) + "," + formatDouble(r.smoothing_ms) + "," +
         formatDouble(r.total_ms) + "," + b01(r.preplan_budget_limited) + "," +
         formatDouble(r.preplan_gap) + "," + formatDouble(r.preplan_relative_gap) + "," +
         std::to_string(r.planned.size()) + "," + std::to_string(r.viewpoints.size()) + "," +
         std::to_string(r.predicted_target.size()) + "," + textformat::csvField(r.message) + "\n";
  }
  return s;
}

void writeMetricsJson(const std::string& path, const RunMetrics& m, const std::string& run_name,
                      const RunVerdict* verdict) {
  writeFileAtomic(path, metricsJsonText(m, run_name, verdict));
}
void writeMetricsCsv(const std::string& path, const RunMetrics& m, const std::string& run_name,
                     const RunVerdict* verdict) {
  writeFileAtomic(path, metricsCsvText(m, run_name, verdict));
}
void writeMetricsMarkdown(const std::string& path, const RunMetrics& m, const std::string& run_name,
                          const RunVerdict* verdict) {
  writeFileAtomic(path, metricsMarkdownText(m, run_name, verdict));
}
void writeSamplesCsv(const std::string& path, const RunRecord& run) {
  writeFileAtomic(path, samplesCsvText(run));
}
void writeReplansCsv(const std::string& path, const RunRecord& run) {
  writeFileAtomic(path, replansCsvText(run));
}

}  // namespace cinechaser
