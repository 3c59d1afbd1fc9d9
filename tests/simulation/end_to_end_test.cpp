#include <cinechaser/io/RawlogReader.h>
#include <cinechaser/report/ChaseRun.h>
#include <cinechaser/report/RunOutputFolder.h>
#include <cinechaser/report/RunRawlog.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace cinechaser {
namespace {

constexpr double kMaxOcclusionFraction = 0.05;  // of the run time, with the default weights
constexpr double kMaxOutOfFovFraction = 0.05;

const std::string kScenario = std::string(CINECHASER_TEST_DATA_DIR) + "/short_city.ini";

const Scenario& shortCity() {
  static const Scenario sc = loadScenario(kScenario);
  return sc;
}

TEST(EndToEnd, ShortCityChaseIsSafeAndKeepsTheTargetInView) {
  const RunRecord run = simulate(shortCity());
  const RunMetrics m = computeMetrics(run);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.1);
  EXPECT_LE(m.occlusion_duration_s, kMaxOcclusionFraction * m.sim_duration_s);
  EXPECT_LE(m.out_of_fov_duration_s, kMaxOutOfFovFraction * m.sim_duration_s);
  EXPECT_GT(m.mean_visibility_m, 0.3);
  EXPECT_NEAR(m.mean_tracking_distance_m, shortCity().chase.preplanner.d_des, 0.6);
  EXPECT_GE(m.replans,
            static_cast<int>(m.sim_duration_s / shortCity().chase.pipeline.replan_period) - 5);
  EXPECT_EQ(m.replan_failures, 0);
  EXPECT_NEAR(m.target_mean_speed_mps, shortCity().target.length() / m.sim_duration_s, 1e-9);
}

TEST(EndToEnd, FixedSeedGivesTheSameRun) {
  Scenario sc = shortCity();
  sc.simulation.noise_std = 0.05;
  sc.simulation.dropout_probability = 0.1;
  sc.simulation.duration = 12.0;
  const RunRecord a = simulate(sc), b = simulate(sc);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  ASSERT_EQ(a.observations.size(), b.observations.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].chaser, b.samples[i].chaser) << "sample " << i;
    ASSERT_EQ(a.samples[i].psi, b.samples[i].psi) << "sample " << i;
  }
  sc.simulation.seed += 1;
  const RunRecord c = simulate(sc);
  EXPECT_NE(a.observations.size() == c.observations.size() &&
                a.observations.back().position == c.observations.back().position,
            true)
      << "another seed should give other observations";
}

TEST(EndToEnd, HigherVisibilityWeightRaisesVisibilityAndFlightDistance) {
  Scenario sc = shortCity();
  sc.chase.preplanner.w_v = 1.0;
  const RunMetrics low = computeMetrics(simulate(sc));
  sc.chase.preplanner.w_v = 5.0;
  const RunMetrics high = computeMetrics(simulate(sc));
  EXPECT_GT(high.mean_visibility_m, low.mean_visibility_m);
  EXPECT_GT(high.flight_distance_m, low.flight_distance_m);
  EXPECT_LE(high.occlusion_duration_s, low.occlusion_duration_s);
  EXPECT_EQ(low.collisions, 0);
  EXPECT_EQ(high.collisions, 0);
}

TEST(EndToEnd, RunOutputsAreCompleteAndTheRawlogReadsBack) {
  Scenario sc = shortCity();
  sc.simulation.duration = 6.0;
  const std::string out = ::testing::TempDir() + "/e2e_out";
  std::filesystem::remove_all(out);
  const RunOutput r = runScenario(sc, out);
  for (const char* f : {"metrics.json", "metrics.md", "metrics.csv", "samples.csv", "replans.csv",
                        "run.rawlog", "topdown.png", "timeplots.png", "config.ini"})
    EXPECT_TRUE(std::filesystem::exists(r.directory + "/" + f)) << f;
  // No temporary folder or file is left behind.
  for (const auto& e : std::filesystem::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  // The rawlog holds one drone pose per sample, one plan per replan, every observation.
  std::map<std::string, std::size_t> counts;
  RawlogReader reader(r.directory + "/run.rawlog");
  RawlogReader::Entry entry;
  while (reader.next(entry)) {
    ASSERT_TRUE(entry.observation) << "entry " << entry.index << " is not an observation";
    counts[entry.observation->sensorLabel]++;
  }
  EXPECT_EQ(counts[kRawlogDrone], r.record.samples.size());
  EXPECT_EQ(counts[kRawlogPlan], r.record.replans.size());
  EXPECT_EQ(counts[kRawlogTargetObservation], r.record.observations.size());
}

TEST(EndToEnd, BadScenarioFilesGiveClearErrors) {
  const std::string dir = ::testing::TempDir();
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string base = "[include]\nfiles = " + std::string(CINECHASER_SOURCE_DIR) +
                           "/config/planner.ini " + std::string(CINECHASER_SOURCE_DIR) +
                           "/config/city_world.ini\n";
  auto message = [](const std::string& path, const std::vector<std::string>& overrides = {}) {
    try {
      loadScenario(path, overrides);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(message(write("typo.ini", base + "[preplaner]\nw_v = 5\n"))
                .find("unknown section [preplaner]"),
            std::string::npos);
  EXPECT_NE(message(write("key.ini", base + "[target]\nwaypoints = 0 0 0; 1 0 0\nsped = 1\n"))
                .find("unknown key 'sped'"),
            std::string::npos);
  EXPECT_NE(message(write("val.ini", base + "[target]\nwaypoints = 0 0 0; 1 0 0\nspeed = -1\n"))
                .find("[target] speed = -1"),
            std::string::npos);
  EXPECT_NE(message(write("file.ini", base + "[target]\ntype = csv\nfile = nowhere.csv\n"))
                .find("nowhere.csv"),
            std::string::npos);
  // A choice is parsed once, and a misspelt one names the allowed values.
  EXPECT_NE(message(kScenario, {"simulation.chaser_model=exakt"})
                .find("[simulation] chaser_model = exakt: must be one of exact | second_order"),
            std::string::npos);
  EXPECT_NE(message(kScenario, {"target.type=cvs"}).find("[target] type = cvs: must be one of"),
            std::string::npos);
  EXPECT_NE(message(kScenario, {"preplanner.w_v"}).find("expected section.key=value"),
            std::string::npos);
  EXPECT_NE(message(kScenario, {"nosuch.w_v=1"}).find("unknown section [nosuch]"),
            std::string::npos);
  EXPECT_NE(message(dir + "/missing.ini").find("missing.ini"), std::string::npos);
}

}  // namespace
}  // namespace cinechaser
