#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/report/SummaryTable.h>

#include <algorithm>
#include <functional>

#include <cinechaser/io/TextFormat.h>

namespace cinechaser {
namespace {

using textformat::formatFixed;

std::string markdownCell(std::string s) {
  std::string out;
  for (const char c : s) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

/// "median / p95 / p99 / max" of `t`, 2 decimals.
std::string quantilesCell(const TimingStats& t) {
  return formatFixed(t.median, 2) + " / " + formatFixed(t.p95, 2) + " / " + formatFixed(t.p99, 2) +
         " / " + formatFixed(t.max, 2);
}

}  // namespace

SummaryTable::SummaryTable(std::vector<SummaryColumn> columns) : columns_(std::move(columns)) {
  auto metricRow = [&](const std::string& name,
                       const std::function<std::string(const RunMetrics&)>& f) {
    Row r{name, {}};
    for (const auto& c : columns_) r.cells.push_back(f(c.metrics));
    rows_.push_back(std::move(r));
  };
  Row header{"run", {}};
  for (const auto& c : columns_) header.cells.push_back(c.run);
  rows_.push_back(std::move(header));
  metricRow("target speed [m/s]",
            [](const RunMetrics& m) { return formatFixed(m.target_mean_speed_mps, 2); });

  std::vector<std::string> names;
  for (const auto& c : columns_) {
    for (const auto& p : c.parameters) {
      if (std::find(names.begin(), names.end(), p.first) == names.end()) names.push_back(p.first);
    }
  }
  for (const auto& n : names) {
    Row r{n, {}};
    for (const auto& c : columns_) {
      const auto it = std::find_if(c.parameters.begin(), c.parameters.end(),
                                   [&](const auto& p) { return p.first == n; });
      r.cells.push_back(it == c.parameters.end() ? std::string() : it->second);
    }
    rows_.push_back(std::move(r));
  }
  metricRow("mean ψ [m]", [](const RunMetrics& m) { return formatFixed(m.mean_visibility_m, 3); });
  metricRow("occlusion [s]",
            [](const RunMetrics& m) { return formatFixed(m.occlusion_duration_s, 2); });
  metricRow("flight distance [m]",
            [](const RunMetrics& m) { return formatFixed(m.flight_distance_m, 1); });
  metricRow("flight / target path", [](const RunMetrics& m) {
    return m.target_path_m > 0 ? formatFixed(m.flight_distance_m / m.target_path_m, 2) : "";
  });
  metricRow("out of FOV [s]",
            [](const RunMetrics& m) { return formatFixed(m.out_of_fov_duration_s, 2); });
  metricRow("in frame [%]",
            [](const RunMetrics& m) { return formatFixed(100 * m.in_frame_fraction, 2); });
  metricRow("framing error mean / p95 [deg]", [](const RunMetrics& m) {
    return formatFixed(m.framing_error_mean_deg, 1) + " / " +
           formatFixed(m.framing_error_p95_deg, 1);
  });
  metricRow("view rate mean / p95 [deg/s]", [](const RunMetrics& m) {
    return formatFixed(m.view_rate_mean_dps, 1) + " / " + formatFixed(m.view_rate_p95_dps, 1);
  });
  metricRow("camera jerk mean [m/s³]",
            [](const RunMetrics& m) { return formatFixed(m.camera_jerk_mean, 2); });
  metricRow("loops / side switches", [](const RunMetrics& m) {
    return std::to_string(m.loops_around_target) + " / " + std::to_string(m.side_switches);
  });
  metricRow("recovery events",
            [](const RunMetrics& m) { return std::to_string(m.recovery_events); });
  metricRow("collisions", [](const RunMetrics& m) { return std::to_string(m.collisions); });
  metricRow("min clearance [m]",
            [](const RunMetrics& m) { return formatFixed(m.min_clearance_m, 3); });
  metricRow("replan median [ms]",
            [](const RunMetrics& m) { return formatFixed(m.timing_total_ms.median, 2); });
  metricRow("replan max [ms]",
            [](const RunMetrics& m) { return formatFixed(m.timing_total_ms.max, 2); });
  metricRow("fallbacks", [](const RunMetrics& m) { return std::to_string(m.fallbacks); });
  if (std::any_of(columns_.begin(), columns_.end(),
                  [](const SummaryColumn& c) { return c.metrics.map_scans > 0; })) {
    metricRow("map update median / p95 [ms]", [](const RunMetrics& m) {
      return formatFixed(m.timing_map_update_ms.median, 2) + " / " +
             formatFixed(m.timing_map_update_ms.p95, 2);
    });
    metricRow("map update + replan median / p95 / p99 / max [ms], wall",
              [](const RunMetrics& m) { return quantilesCell(m.timing_map_cycle_ms); });
    metricRow("map update + replan median / p95 / p99 / max [ms], CPU",
              [](const RunMetrics& m) { return quantilesCell(m.timing_map_cycle_cpu_ms); });
    metricRow("envelope seen [%]",
              [](const RunMetrics& m) { return formatFixed(100 * m.envelope_seen_fraction, 1); });
  }
  if (std::any_of(columns_.begin(), columns_.end(),
                  [](const SummaryColumn& c) { return !c.verdict.empty(); })) {
    Row r{"verdict", {}};
    for (const auto& c : columns_) r.cells.push_back(c.verdict);
    rows_.push_back(std::move(r));
  }
}

std::vector<std::string> SummaryTable::rowNames() const {
  std::vector<std::string> n;
  for (const auto& r : rows_) n.push_back(r.name);
  return n;
}

std::string SummaryTable::cell(std::size_t r, std::size_t c) const {
  return rows_.at(r).cells.at(c);
}

std::string SummaryTable::markdown() const {
  std::string s;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    s += "| " + markdownCell(rows_[r].name) + " |";
    for (const auto& c : rows_[r].cells) s += " " + markdownCell(c) + " |";
    s += "\n";
    if (r == 0) {
      s += "|---|";
      for (std::size_t c = 0; c < columns_.size(); ++c) s += "---:|";
      s += "\n";
    }
  }
  return s;
}

std::string SummaryTable::csv() const {
  std::string s;
  for (const auto& r : rows_) {
    s += textformat::csvField(r.name);
    for (const auto& c : r.cells) s += "," + textformat::csvField(c);
    s += "\n";
  }
  return s;
}

std::string onlineMapText(const RunMetrics& m, const std::string& indent) {
  if (m.map_scans == 0) return "";
  const TimingStats& u = m.timing_map_update_ms;
  return indent + "online map: " + std::to_string(m.map_scans) + " scans | update median " +
         formatFixed(u.median, 2) + " ms, p95 " + formatFixed(u.p95, 2) + " ms, max " +
         formatFixed(u.max, 2) + " ms | envelope seen " +
         formatFixed(100 * m.envelope_seen_fraction, 1) + " %\n" + indent +
         "update + replan per scan cycle, median / p95 / p99 / max: wall " +
         quantilesCell(m.timing_map_cycle_ms) + " ms, CPU " +
         quantilesCell(m.timing_map_cycle_cpu_ms) + " ms\n";
}

void writeSummaryTable(const SummaryTable& table, const std::string& markdown_path,
                       const std::string& csv_path) {
  writeFileAtomic(markdown_path, table.markdown());
  writeFileAtomic(csv_path, table.csv());
}

}  // namespace cinechaser
