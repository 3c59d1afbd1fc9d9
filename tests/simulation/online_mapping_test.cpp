#include <cinechaser/simulation/DepthSensor.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/Simulator.h>
#include <cinechaser/world/Visibility.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

const char* kGround =
    "[bounds]\nmin = -11 -5 -0.2\nmax = 11 5 6\n"
    "[ground]\ntype = ground\nz = 0\nthickness = 0.2\nmin = -11 -5\nmax = 11 5\n";
/// The ground of the pillar world (the test with the unseen corner).
const char* kGroundNorth =
    "[bounds]\nmin = -5 -3 -0.2\nmax = 6 8 5\n"
    "[ground]\ntype = ground\nz = 0\nthickness = 0.2\nmin = -5 -3\nmax = 6 8\n";
const char* kTarget = "[target]\ntype = scripted\nwaypoints = -7 0 0.3; 7 0 0.3\nspeed = 0.6\n";

/// A scenario on a primitive world (and its prior) written to a temporary folder.
Scenario scenarioIn(const std::string& name, const std::string& world, const std::string& prior,
                    const std::string& extra, const std::string& target = kTarget) {
  const std::string dir = ::testing::TempDir() + "/online_mapping_" + name;
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/world.ini") << world;
  std::ofstream(dir + "/prior.ini") << prior;
  std::ofstream(dir + "/scenario.ini")
      << "[include]\nfiles = " << CINECHASER_SOURCE_DIR << "/config/planner.ini\n"
      << "[world]\nsource = primitives\npath = world.ini\n"
      << "[world.collision]\nresolution = 0.1\n"
      << "[world.visibility]\nresolution = 0.1\n"
      << target << "[simulation]\ndt = 0.05\ntail = 2\nobservation_rate = 10\nseed = 3\n"
      << extra;
  return loadScenario(dir + "/scenario.ini");
}

TEST(OnlineMapping, ObstacleAbsentFromThePriorIsDiscoveredAndAvoided) {
  // Where the chaser flies 10 s into the chase on the prior (the ground alone): a 1.2 m cube
  // is put there in the true world. The prior does not have it.
  const Scenario nominal = scenarioIn("nominal", kGround, kGround, "");
  const RunRecord nom = simulate(nominal);
  constexpr double kAt = 10.0, kHalf = 0.6;
  mrpt::math::TPoint3D c = nom.samples.back().chaser;
  for (const auto& s : nom.samples)
    if (s.t >= kAt) {
      c = s.chaser;
      break;
    }
  std::ostringstream cube;
  cube << kGround << "[cube]\ntype = box\ncenter = " << c.x << " " << c.y
       << "\nsize = " << 2 * kHalf << " " << 2 * kHalf << "\nheight = " << 2 * kHalf
       << "\nbase_z = " << c.z - kHalf << "\n";
  const std::string extra = "[mapping]\nmode = online\nprior = prior.ini\n";
  const Scenario online = scenarioIn("online", cube.str(), kGround, extra);
  // The plan made on the prior would fly into the cube.
  double nominal_min = 1e9;
  for (const auto& s : nom.samples)
    nominal_min = std::min(nominal_min, online.collision->distance(s.chaser));
  ASSERT_LE(nominal_min, 0.0);
  ASSERT_TRUE(online.mapping_prior);

  const RunRecord rec = simulate(online);
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.0);
  // Discovered: the online map ends with the cube's faces occupied (its inside, never seen,
  // stays as the prior has it).
  ASSERT_TRUE(rec.online_map);
  const GridGeometry& g = rec.online_map->geometry();
  std::size_t cube_occupied = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto p = g.cellCenter(i, j, k);
        if (std::abs(p.x - c.x) > kHalf || std::abs(p.y - c.y) > kHalf ||
            std::abs(p.z - c.z) > kHalf)
          continue;
        cube_occupied += rec.online_map->cell(i, j, k) == OccupancyGrid::kOccupied;
      }
  EXPECT_GT(cube_occupied, 100u);  // its faces: 6 x 12 x 12 cells, some seen
  // The map was built from scans at [mapping] rate, timed; the chase went on.
  EXPECT_NEAR(static_cast<double>(m.map_scans), 10.0 * m.sim_duration_s, 2.0);
  EXPECT_GT(m.timing_map_update_ms.median, 0.0);
  // Each scan's control cycle (update + replan) is timed, wall and thread CPU: the cycle holds
  // the update, and a thread's CPU time cannot exceed the wall time it spans.
  constexpr double kClockSlackMs = 0.05;
  std::size_t cycles_with_more_than_the_update = 0;
  for (const auto& sc : rec.scans) {
    EXPECT_GT(sc.update_cpu_ms, 0.0);
    EXPECT_GE(sc.cycle_cpu_ms + kClockSlackMs, sc.update_cpu_ms);
    EXPECT_GE(sc.cycle_ms + kClockSlackMs, sc.update_ms);
    EXPECT_LE(sc.cycle_cpu_ms, sc.cycle_ms + kClockSlackMs);
    cycles_with_more_than_the_update += sc.cycle_cpu_ms > sc.update_cpu_ms;
  }
  EXPECT_GT(cycles_with_more_than_the_update, rec.scans.size() / 2);
  EXPECT_GE(m.timing_map_cycle_cpu_ms.p99, m.timing_map_cycle_cpu_ms.median);
  EXPECT_GE(m.timing_map_cycle_cpu_ms.max, m.timing_map_cycle_cpu_ms.p99);
  EXPECT_GT(m.envelope_seen_fraction, 0.99);  // the prior knows the whole envelope
  EXPECT_GT(m.in_frame_fraction, 0.9);
}

TEST(OnlineMapping, WithoutAPriorTheChaseSeesItsWayAndStaysClear) {
  const Scenario sc = scenarioIn("no_prior", kGround, kGround, "[mapping]\nmode = online\n");
  EXPECT_FALSE(sc.mapping_prior);
  const RunRecord rec = simulate(sc);
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.0);
  EXPECT_GT(m.envelope_seen_fraction, 0.2);
  EXPECT_LT(m.envelope_seen_fraction, 1.0);
  EXPECT_GT(m.in_frame_fraction, 0.9);
  std::size_t returns = 0;
  for (const auto& s : rec.scans) returns += s.points.size();
  EXPECT_GT(returns, rec.scans.size() * 100);  // the ground, ahead and below
}

TEST(OnlineMapping, ForecastRunsIntoSpaceTheDroneHasNotSeen) {
  // A sensor of 2.5 m range, the chaser about 1.3 m behind the target: the 4 s forecast of a
  // target walking straight on at 0.6 m/s ends 2.4 m ahead of it, past what has been seen.
  // Unknown space blocks the drone, not the target: the forecast must not stop at its edge.
  const Scenario sc =
      scenarioIn("forecast", kGround, kGround, "[mapping]\nmode = online\nrange = 2.5\n");
  ASSERT_DOUBLE_EQ(sc.chase.prediction.horizon, 4.0);
  const RunRecord rec = simulate(sc);
  constexpr double kSpeed = 0.6, kEndX = 7.0;
  std::vector<double> progress;  // forecast's end ahead of the target, over speed * horizon
  for (const auto& r : rec.replans) {
    if (!r.new_prediction || r.predicted_target.empty() || r.t < 2.0) continue;
    const RunSample* at = nullptr;
    for (const auto& smp : rec.samples)
      if (smp.t >= r.t) {
        at = &smp;
        break;
      }
    ASSERT_NE(at, nullptr);
    // Forecasts whose horizon reaches the last waypoint stop there.
    if (at->target.x + kSpeed * sc.chase.prediction.horizon > kEndX - 0.2) continue;
    progress.push_back((r.predicted_target.back().x - at->target.x) /
                       (kSpeed * sc.chase.prediction.horizon));
  }
  ASSERT_GT(progress.size(), 5u);
  std::sort(progress.begin(), progress.end());
  const double median = progress[progress.size() / 2];
  EXPECT_GT(median, 0.85) << "of " << progress.size() << " forecasts, lowest " << progress.front();
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.in_frame_fraction, 0.9);
}

/// Share of the target's positions (its sampled aim points from 2 s on) that a depth scan had
/// in view at least `lead` seconds, and at most the forecast's horizon, before the target got
/// there: inside the scan's field of view and range, on a free line of sight in the true world.
double shareSeenAhead(const Scenario& sc, const RunRecord& rec, double lead) {
  const MappingOptions& m = sc.mapping;
  const double horizon = sc.chase.prediction.horizon;
  std::size_t seen = 0, samples = 0;
  for (const auto& smp : rec.samples) {
    if (smp.t < 2.0) continue;
    ++samples;
    for (const auto& scan : rec.scans) {
      if (scan.t > smp.t - lead || scan.t < smp.t - horizon) continue;
      const double dx = smp.aim.x - scan.origin.x, dy = smp.aim.y - scan.origin.y,
                   dz = smp.aim.z - scan.origin.z;
      const double across = std::hypot(dx, dy);
      if (std::hypot(across, dz) > m.range) continue;
      const double bearing = std::remainder(std::atan2(dy, dx) - scan.yaw, 2 * M_PI);
      const double below = -std::atan2(dz, across) - scan.pitch_down;
      if (std::abs(bearing) > m.hfov / 2 || std::abs(below) > m.vfov / 2) continue;
      if (visibility(*sc.visibility, scan.origin, smp.aim) <= 0) continue;
      ++seen;
      break;
    }
  }
  return samples ? static_cast<double>(seen) / samples : 0.0;
}

/// The pillar world of random world 18 online with this `look`: the drone starts south of a
/// pillar it has not seen behind; the target walks up its west side and round its north side.
Scenario pillarScenario(const std::string& look) {
  const std::string pillar = std::string(kGroundNorth) +
                             "[pillar]\ntype = cylinder\ncenter = 0.28 3.18\nradius = 1.09\n"
                             "height = 3.4\n";
  const std::string target =
      "[target]\ntype = scripted\nwaypoints = -1.3 2.5 0.3; -1.5 4.1 0.3; -0.1 4.9 0.3; "
      "0.7 4.9 0.3; 1.1 4.7 0.3; 3.5 2.5 0.3\nspeed = 0.66\n";
  return scenarioIn(
      "corner_" + look, pillar, kGroundNorth,
      "chaser_start = -0.96 0.43 1.25\n[mapping]\nmode = online\nlook = " + look + "\n", target);
}

TEST(OnlineMapping, SensorLookingAtTheForecastSeesWhereTheTargetWalksBehindAPillar) {
  // With look = travel the drone lost the target behind the pillar of random world 18 for
  // 2.1 s (alone, the pillar costs no occlusion). Looking along its travel, the sensor sees
  // where the drone flies; looking at the forecast every other scan, it sees the space the
  // target walks into before it is there.
  auto run = [&](const char* look) {
    const Scenario sc = pillarScenario(look);
    const RunRecord rec = simulate(sc);
    return std::make_pair(computeMetrics(rec), shareSeenAhead(sc, rec, 1.0));
  };
  const auto [travel, travel_seen] = run("travel");
  const auto [forecast, forecast_seen] = run("forecast");
  EXPECT_EQ(forecast.collisions, 0);
  EXPECT_EQ(forecast.occlusion_duration_s, 0.0);
  EXPECT_GE(forecast.in_frame_fraction, 0.99);
  // Seen at least 1 s before the target got there: all of its positions looking at the
  // forecast, 82 % looking along the travel.
  EXPECT_GT(forecast_seen, 0.95) << "travel: " << travel_seen;
  EXPECT_LT(travel_seen, forecast_seen - 0.1);
  EXPECT_GT(forecast.mean_visibility_m, travel.mean_visibility_m);
}

TEST(OnlineMapping, AfterAFailedReplanTheSensorLooksWhereTheDroneFlies) {
  // look = forecast while the replans in [4, 6) s fail: from the first failed replan until the
  // next adopted one every scan looks as travel (the drone's flight envelope is what the
  // planner lacks then); before and after, every other scan looks at the forecast. The yaw
  // travel would give is rebuilt from the samples (velocity by central differences).
  const Scenario sc = pillarScenario("forecast");
  SimulationFaults faults;
  faults.stage_failures = {{4.0, 6.0}};
  const RunRecord rec = simulate(sc, {}, faults);
  double failed_from = -1, adopted_again = -1;
  for (const auto& r : rec.replans) {
    if (r.status == ReplanStatus::kNotDue) continue;
    if (!r.ok && failed_from < 0) failed_from = r.t;
    if (r.ok && failed_from >= 0 && adopted_again < 0) adopted_again = r.t;
  }
  ASSERT_GE(failed_from, 4.0);
  ASSERT_GE(adopted_again, 6.0);
  const double dt = rec.samples[1].t - rec.samples[0].t;
  std::size_t as_travel = 0, off_travel_before = 0, checked = 0;
  for (const auto& scan : rec.scans) {
    const auto near = std::min_element(rec.samples.begin() + 1, rec.samples.end() - 1,
                                       [&](const auto& a, const auto& b) {
                                         return std::abs(a.t - scan.t) < std::abs(b.t - scan.t);
                                       });
    const Eigen::Vector2d v((near[1].chaser.x - near[-1].chaser.x) / (2 * dt),
                            (near[1].chaser.y - near[-1].chaser.y) / (2 * dt));
    // Near the speed where travel switches between velocity and camera the rebuilt velocity
    // cannot tell which one the sensor used.
    if (std::abs(v.norm() - MappingOptions::kLookTravelMinSpeed) < 0.05) continue;
    const double travel =
        sensorYaw(MappingOptions::Look::kTravel, scan.origin, v, near->yaw, std::nullopt, 0);
    const bool off = std::abs(std::remainder(scan.yaw - travel, 2 * M_PI)) > 0.1;
    if (scan.t > failed_from + 0.06 && scan.t < adopted_again) {
      ++checked;
      as_travel += !off;
    } else if (scan.t < failed_from) {
      off_travel_before += off;
    }
  }
  EXPECT_GT(checked, 10u);
  EXPECT_EQ(as_travel, checked) << "of " << checked << " scans looked as travel";
  // The forecast scans before the failures did look elsewhere, so the check can tell them apart.
  EXPECT_GT(off_travel_before, 5u);
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
}

TEST(OnlineMapping, MappingSectionIsStrict) {
  EXPECT_THROW(scenarioIn("typo", kGround, kGround, "[mapping]\nmode = online\nrnage = 5\n"),
               ConfigError);
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(
      [&] { scenarioIn("bad_mode", kGround, kGround, "[mapping]\nmode = offline\n"); },
      {"[mapping] mode = offline"}));
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(
      [&] {
        scenarioIn("bad_prior", kGround, kGround, "[mapping]\nmode = online\nprior = map.txt\n");
      },
      {"[mapping] prior = "}));
}

}  // namespace
}  // namespace cinechaser
