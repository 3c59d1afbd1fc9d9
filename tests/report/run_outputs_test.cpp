#include <cinechaser/report/RunOutputs.h>
#include <cinechaser/report/SummaryTable.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <sstream>

#include "IoTestUtil.h"
#include "StrictJson.h"
#include "SyntheticRun.h"

namespace cinechaser {
namespace {

using testing::Json;
using testing::StrictJsonParser;

constexpr double kExact = 0;  // shortest round-trip formatting must give the same double

std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f(1);
    bool q = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (q && c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        f.back() += line[++i];
      else if (c == '"')
        q = !q;
      else if (c == ',' && !q)
        f.emplace_back();
      else
        f.back() += c;
    }
    rows.push_back(f);
  }
  return rows;
}

TEST(StrictJsonChecker, RejectsInvalidJson) {
  // The checker itself must fail on what a careless writer produces.
  for (const char* bad :
       {"{\"a\": nan}", "{\"a\": NaN}", "{\"a\": inf}", "{\"a\": 1,}", "{\"a\": 1} x",
        "{\"a\": 1, \"a\": 2}", "{\"a\": .5}", "{\"a\": 01}", "{'a': 1}", "[1 2]"}) {
    EXPECT_THROW(StrictJsonParser::parse(bad), std::runtime_error) << bad;
  }
  EXPECT_EQ(
      StrictJsonParser::parse("{\"a\": [1, -2.5e3, null, true, \"x\\\"y\"]}").at("a").array.size(),
      5u);
}

TEST(RunOutputs, MetricsJsonHasTheIssueKeysAndRoundTrips) {
  const RunRecord run = testing::syntheticRun();
  const RunMetrics m = computeMetrics(run);
  testing::TempDir d;
  writeMetricsJson(d.file("metrics.json"), m, "run \"A\"\\1");
  const Json j = StrictJsonParser::parse(testing::readText(d.file("metrics.json")));
  ASSERT_EQ(j.type, Json::Type::kObject);
  EXPECT_EQ(j.at("run").string, "run \"A\"\\1");
  const std::vector<std::pair<std::string, double>> scalars = {
      {"target_mean_speed_mps", m.target_mean_speed_mps},
      {"mean_visibility_m", m.mean_visibility_m},
      {"occlusion_duration_s", m.occlusion_duration_s},
      {"out_of_fov_duration_s", m.out_of_fov_duration_s},
      {"flight_distance_m", m.flight_distance_m},
      {"min_clearance_m", m.min_clearance_m},
      {"collisions", m.collisions},
      {"mean_tracking_distance_m", m.mean_tracking_distance_m},
      {"replans", m.replans},
      {"replan_failures", m.replan_failures},
      {"fallbacks", m.fallbacks},
      {"sim_duration_s", m.sim_duration_s},
      {"target_path_m", m.target_path_m},
      {"in_frame_fraction", m.in_frame_fraction},
      {"max_out_of_frame_s", m.max_out_of_frame_s},
      {"framing_error_mean_deg", m.framing_error_mean_deg},
      {"framing_error_p95_deg", m.framing_error_p95_deg},
      {"view_rate_mean_dps", m.view_rate_mean_dps},
      {"view_rate_p95_dps", m.view_rate_p95_dps},
      {"camera_jerk_mean", m.camera_jerk_mean},
      {"camera_jerk_p95", m.camera_jerk_p95},
      {"loops_around_target", m.loops_around_target},
      {"side_switches", m.side_switches},
      {"recovery_events", m.recovery_events},
      {"map_scans", m.map_scans},
      {"envelope_seen_fraction", m.envelope_seen_fraction}};
  for (const auto& [k, v] : scalars) {
    ASSERT_TRUE(j.has(k)) << k;
    EXPECT_EQ(j.at(k).type, Json::Type::kNumber) << k;
    EXPECT_NEAR(j.at(k).number, v, kExact) << k;
  }
  // The synthetic run's known values (independent of computeMetrics' code).
  EXPECT_EQ(j.at("replans").number, 10);
  EXPECT_EQ(j.at("fallbacks").number, 1);
  EXPECT_EQ(j.at("replan_failures").number, 1);
  const Json& t = j.at("timing_ms");
  const std::vector<std::pair<std::string, const TimingStats*>> phases = {
      {"prediction", &m.timing_prediction_ms}, {"preplanning", &m.timing_preplanning_ms},
      {"smoothing", &m.timing_smoothing_ms},   {"total", &m.timing_total_ms},
      {"map_update", &m.timing_map_update_ms}, {"map_update_cpu", &m.timing_map_update_cpu_ms},
      {"map_cycle", &m.timing_map_cycle_ms},   {"map_cycle_cpu", &m.timing_map_cycle_cpu_ms}};
  ASSERT_EQ(t.object.size(), 8u);
  for (const auto& [phase, s] : phases) {
    EXPECT_NEAR(t.at(phase).at("median").number, s->median, kExact) << phase;
    EXPECT_NEAR(t.at(phase).at("p95").number, s->p95, kExact) << phase;
    EXPECT_NEAR(t.at(phase).at("p99").number, s->p99, kExact) << phase;
    EXPECT_NEAR(t.at(phase).at("max").number, s->max, kExact) << phase;
    EXPECT_EQ(t.at(phase).object.size(), 4u);
  }
  EXPECT_EQ(d.list(), std::vector<std::string>{"metrics.json"});
}

TEST(RunOutputs, NonFiniteNumbersBecomeNull) {
  RunMetrics m;
  m.min_clearance_m = std::numeric_limits<double>::infinity();
  m.mean_visibility_m = std::numeric_limits<double>::quiet_NaN();
  m.timing_total_ms.max = -std::numeric_limits<double>::infinity();
  m.flight_distance_m = 1e-300;
  const Json j = StrictJsonParser::parse(metricsJsonText(m, "x"));
  EXPECT_EQ(j.at("min_clearance_m").type, Json::Type::kNull);
  EXPECT_EQ(j.at("mean_visibility_m").type, Json::Type::kNull);
  EXPECT_EQ(j.at("timing_ms").at("total").at("max").type, Json::Type::kNull);
  EXPECT_EQ(j.at("flight_distance_m").number, 1e-300);
}

TEST(RunOutputs, SamplesAndReplansCsv) {
  const RunRecord run = testing::syntheticRun(30);
  const auto s = parseCsv(samplesCsvText(run));
  ASSERT_EQ(s.size(), 31u);
  const auto& h = s[0];
  auto col = [&](const std::string& n) {
    const auto it = std::find(h.begin(), h.end(), n);
    EXPECT_NE(it, h.end()) << n;
    return static_cast<std::size_t>(it - h.begin());
  };
  for (std::size_t r = 1; r < s.size(); ++r) {
    ASSERT_EQ(s[r].size(), h.size());
    const RunSample& x = run.samples[r - 1];
    EXPECT_EQ(std::stod(s[r][col("t")]), x.t);
    EXPECT_EQ(std::stod(s[r][col("chaser_x")]), x.chaser.x);
    EXPECT_EQ(std::stod(s[r][col("aim_z")]), x.aim.z);
    EXPECT_EQ(std::stod(s[r][col("yaw")]), x.yaw);
    EXPECT_EQ(s[r][col("line_of_sight_free")], x.line_of_sight_free ? "1" : "0");
    EXPECT_EQ(s[r][col("in_fov")], x.in_fov ? "1" : "0");
  }
  const auto p = parseCsv(replansCsvText(run));
  ASSERT_EQ(p.size(), run.replans.size() + 1);
  const auto& ph = p[0];
  auto pcol = [&](const std::string& name) {
    const auto it = std::find(ph.begin(), ph.end(), name);
    EXPECT_NE(it, ph.end()) << name;
    return static_cast<std::size_t>(it - ph.begin());
  };
  for (std::size_t r = 1; r < p.size(); ++r) {
    ASSERT_EQ(p[r].size(), p[0].size()) << "row " << r;
    EXPECT_EQ(p[r][pcol("status")], toString(run.replans[r - 1].status));
    EXPECT_EQ(p[r][pcol("replanned")], run.replans[r - 1].replanned ? "1" : "0");
    EXPECT_EQ(p[r][pcol("fallback")], toString(run.replans[r - 1].fallback));
    EXPECT_EQ(p[r][pcol("message")],
              run.replans[r - 1].message);  // quoted text with a comma survives
    EXPECT_EQ(std::stod(p[r][pcol("total_ms")]), run.replans[r - 1].total_ms);
    EXPECT_EQ(p[r][pcol("planned_points")], "6");
  }
}

TEST(RunOutputs, MetricsCsvAndMarkdown) {
  const RunMetrics m = computeMetrics(testing::syntheticRun());
  const auto rows = parseCsv(metricsCsvText(m, "A"));
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_EQ(rows[0].size(), rows[1].size());
  EXPECT_EQ(rows[0].size(), 1u + 26u + 32u);  // run, 26 scalars, 8 timings x 4
  const auto it = std::find(rows[0].begin(), rows[0].end(), "timing_ms_total_p95");
  ASSERT_NE(it, rows[0].end());
  EXPECT_EQ(std::stod(rows[1][it - rows[0].begin()]), m.timing_total_ms.p95);
  const std::string md = metricsMarkdownText(m, "A");
  EXPECT_NE(md.find("| metric | value | unit |"), std::string::npos);
  EXPECT_NE(md.find("| collisions (episodes) | 0 |  |"), std::string::npos) << md;
  // 26 scalars + 8 timing lines + header, separator: every row has 4 pipes.
  int table_rows = 0;
  std::istringstream in(md);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '|') continue;
    ++table_rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), '|'), 4) << line;
  }
  EXPECT_EQ(table_rows, 2 + 26 + 8);
  EXPECT_NE(md.find("| time, map_cycle_cpu (median / p95 / p99 / max) | "), std::string::npos)
      << md;
}

TEST(RunOutputs, MetricsCsvCarriesTheVerdictAndItsReasons) {
  const RunMetrics m = computeMetrics(testing::syntheticRun());
  RunVerdict v;
  v.level = VerdictLevel::kDegraded;
  v.reasons = {"7 of 20 replans failed", "warning before the run: target, inside \"walls\""};
  const auto rows = parseCsv(metricsCsvText(m, "A", &v));
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_EQ(rows[0].size(), 3u + 26u + 32u);  // run, verdict, reasons, 26 scalars, timings
  ASSERT_EQ(rows[1].size(), rows[0].size());
  EXPECT_EQ(rows[0][1], "verdict");
  EXPECT_EQ(rows[0][2], "verdict_reasons");
  EXPECT_EQ(rows[1][1], "degraded");
  EXPECT_EQ(rows[1][2], v.reasons[0] + "; " + v.reasons[1]);  // comma and quotes survive
  const RunVerdict ok;
  const auto ok_rows = parseCsv(metricsCsvText(m, "A", &ok));
  EXPECT_EQ(ok_rows[1][1], "ok");
  EXPECT_EQ(ok_rows[1][2], "");
}

TEST(SummaryTable, ShapedLikeTableOne) {
  RunMetrics a, b;
  a.target_mean_speed_mps = 0.36;
  a.mean_visibility_m = 0.608;
  a.occlusion_duration_s = 0.099;
  a.flight_distance_m = 40.8;
  a.min_clearance_m = 0.31;
  a.timing_total_ms.median = 7.25;
  b = a;
  b.mean_visibility_m = 0.843;
  b.occlusion_duration_s = 0;
  b.flight_distance_m = 49.9;
  const SummaryTable t({{"A", a, {{"w_v", "1"}}}, {"A", b, {{"w_v", "5"}, {"seed", "7"}}}});
  const auto names = t.rowNames();
  ASSERT_GE(names.size(), 8u);
  EXPECT_EQ(names[0], "run");
  EXPECT_EQ(names[1], "target speed [m/s]");
  EXPECT_EQ(names[2], "w_v");
  EXPECT_EQ(names[3], "seed");
  EXPECT_EQ(names[4], "mean ψ [m]");
  EXPECT_EQ(names[5], "occlusion [s]");
  EXPECT_EQ(names[6], "flight distance [m]");
  EXPECT_EQ(t.columns(), 2u);
  EXPECT_EQ(t.cell(1, 0), "0.36");
  EXPECT_EQ(t.cell(2, 1), "5");
  EXPECT_EQ(t.cell(3, 0), "");  // first run has no seed
  EXPECT_EQ(t.cell(4, 1), "0.843");
  EXPECT_EQ(t.cell(6, 0), "40.8");
  const auto find = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  EXPECT_EQ(t.cell(find("collisions"), 0), "0");
  EXPECT_EQ(t.cell(find("min clearance [m]"), 0), "0.310");
  EXPECT_EQ(t.cell(find("replan median [ms]"), 1), "7.25");
  EXPECT_EQ(find("verdict"), names.size());  // no column gives a verdict: no row
  const SummaryTable tv({{"A", a, {}, "ok"}, {"B", b, {}, "failed"}});
  const auto vnames = tv.rowNames();
  ASSERT_EQ(vnames.back(), "verdict");
  EXPECT_EQ(tv.cell(vnames.size() - 1, 0), "ok");
  EXPECT_EQ(tv.cell(vnames.size() - 1, 1), "failed");

  const std::string md = t.markdown();
  EXPECT_EQ(md.substr(0, md.find('\n')), "| run | A | A |");
  EXPECT_NE(md.find("\n|---|---:|---:|\n| target speed [m/s] | 0.36 | 0.36 |\n"), std::string::npos)
      << md;
  const auto csv = parseCsv(t.csv());
  ASSERT_EQ(csv.size(), t.rows());
  for (std::size_t r = 0; r < csv.size(); ++r) {
    ASSERT_EQ(csv[r].size(), 3u);
    EXPECT_EQ(csv[r][0], names[r]);
    EXPECT_EQ(csv[r][2], t.cell(r, 1));
  }
  testing::TempDir d;
  writeSummaryTable(t, d.file("summary.md"), d.file("summary.csv"));
  EXPECT_EQ(testing::readText(d.file("summary.md")), md);
  EXPECT_EQ(testing::readText(d.file("summary.csv")), t.csv());
}

TEST(SummaryTable, OnlineRunsAddTheMapRowsWithTheCycleQuantiles) {
  RunMetrics known, online;
  online.map_scans = 120;
  online.timing_map_update_ms = {4.5, 9.25, 11.0, 12.5};
  online.timing_map_cycle_ms = {20.0, 40.0, 60.0, 80.0};
  online.timing_map_cycle_cpu_ms = {5.0, 10.5, 15.25, 30.0};
  online.envelope_seen_fraction = 0.4567;
  EXPECT_EQ(SummaryTable({{"K", known, {}, ""}}).rowNames().size() + 4,
            SummaryTable({{"K", known, {}, ""}, {"O", online, {}, ""}}).rowNames().size());
  const SummaryTable t({{"K", known, {}, ""}, {"O", online, {}, ""}});
  const auto names = t.rowNames();
  const auto row = [&](const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    EXPECT_NE(it, names.end()) << n;
    return static_cast<std::size_t>(it - names.begin());
  };
  EXPECT_EQ(t.cell(row("map update median / p95 [ms]"), 1), "4.50 / 9.25");
  EXPECT_EQ(t.cell(row("map update + replan median / p95 / p99 / max [ms], wall"), 1),
            "20.00 / 40.00 / 60.00 / 80.00");
  EXPECT_EQ(t.cell(row("map update + replan median / p95 / p99 / max [ms], CPU"), 1),
            "5.00 / 10.50 / 15.25 / 30.00");
  EXPECT_EQ(t.cell(row("map update + replan median / p95 / p99 / max [ms], CPU"), 0),
            "0.00 / 0.00 / 0.00 / 0.00");
  EXPECT_EQ(t.cell(row("envelope seen [%]"), 1), "45.7");
  // The apps' lines: nothing for a known-map run, both lines for an online one.
  EXPECT_EQ(onlineMapText(known, "  "), "");
  const std::string text = onlineMapText(online, "  ");
  EXPECT_NE(text.find("  online map: 120 scans | update median 4.50 ms, p95 9.25 ms, max 12.50 ms"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("wall 20.00 / 40.00 / 60.00 / 80.00 ms, CPU 5.00 / 10.50 / 15.25 / 30.00"),
            std::string::npos)
      << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2);
}
}  // namespace
}  // namespace cinechaser
