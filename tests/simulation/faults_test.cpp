// Faults in the closed loop. Each scenario injects one fault into a simulated
// chase and checks the three guarantees: the chaser stays collision-free (min_clearance_m > 0),
// the pipeline reports what happened (navigator events, replan statuses, StepReport), and
// normal chasing resumes once the inputs recover.
#include <cinechaser/simulation/Simulator.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace cinechaser {
namespace {

constexpr double kRecoveryDelay = 4.0;  // [s] allowed after a fault ends before "normal" is checked
constexpr double kMinRecoveredVisible =
    0.8;                               // fraction of recovered samples with a free line of sight
constexpr double kTrackingBand = 1.5;  // [m] recovered mean tracking distance within d_des +- this
constexpr double kForecastTol = 1.5;   // [m] forecast of a recovered replan vs the true target
constexpr double kFaultStart = 8.0;    // [s] when the injected fault starts (short city)

const std::string kShortCity = std::string(CINECHASER_TEST_DATA_DIR) + "/short_city.ini";

const Scenario& shortCity() {
  static const Scenario sc = loadScenario(kShortCity);
  return sc;
}

/// Navigator events, in run-relative seconds.
struct EventLog : public ChaseEventListener {
  Timestamp start = timestampFromSeconds(1.0e9);  // simulate()'s fixed epoch
  std::vector<double> lost, reacquired, failed, fallbacks;
  std::vector<ReplanStatus> failed_status;
  std::vector<StepReport::Fallback> fallback_kind;
  double rel(Timestamp t) const { return secondsBetween(start, t); }
  void onTargetLost(Timestamp t) override { lost.push_back(rel(t)); }
  void onTargetReacquired(Timestamp t) override { reacquired.push_back(rel(t)); }
  void onReplanFailed(Timestamp t, ReplanStatus s, const std::string&) override {
    failed.push_back(rel(t));
    failed_status.push_back(s);
  }
  void onFallbackEngaged(Timestamp t, StepReport::Fallback f, const std::string&) override {
    fallbacks.push_back(rel(t));
    fallback_kind.push_back(f);
  }
  int failedIn(double a, double b) const {
    int n = 0;
    for (double t : failed) n += t >= a && t < b;
    return n;
  }
};

RunRecord run(const Scenario& sc, SimulationFaults faults, EventLog& log) {
  faults.listener = &log;
  RunRecord rec = simulate(sc, {}, faults);
  EXPECT_EQ(rec.start, log.start);
  return rec;
}

/// The chaser never touched an obstacle (on the field in force at each sample).
void expectCollisionFree(const RunRecord& rec) {
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.0);
}

/// After `t_ok`: every replan was adopted, each forecast starts near the true target, the
/// target stays in sight and at about the desired distance.
void expectNormalAfter(const Scenario& sc, const RunRecord& rec, double t_ok) {
  int replans = 0;
  for (const auto& r : rec.replans) {
    if (r.t < t_ok) continue;
    ++replans;
    EXPECT_TRUE(r.ok) << "replan at t = " << r.t << " s: " << toString(r.status) << ": "
                      << r.message;
    if (!r.predicted_target.empty()) {
      // The first aim point is H/N ahead; compare it with the true aim point then.
      const double ahead = sc.chase.prediction.horizon / sc.chase.preplanner.N;
      auto truth =
          sc.target.position(std::min(sc.target.endTime(), sc.target.startTime() + r.t + ahead));
      truth.z += sc.chase.pipeline.target_height;
      EXPECT_LT(r.predicted_target.front().distanceTo(truth), kForecastTol)
          << "replan at t = " << r.t << " s";
    }
  }
  EXPECT_GT(replans, 5) << "too few replans after t = " << t_ok << " s";
  int n = 0, visible = 0;
  double dist = 0;
  for (const auto& s : rec.samples) {
    if (s.t < t_ok) continue;
    ++n;
    visible += s.line_of_sight_free;
    dist += s.chaser.distanceTo(s.aim);
  }
  ASSERT_GT(n, 0);
  EXPECT_GE(static_cast<double>(visible) / n, kMinRecoveredVisible);
  EXPECT_NEAR(dist / n, sc.chase.preplanner.d_des, kTrackingBand);
}

// ---------------------------------------------------------------- dropouts

class Dropout : public ::testing::TestWithParam<double> {};

TEST_P(Dropout, ChaseCoastsOnTheForecastAndResumes) {
  const double len = GetParam();
  const Scenario& sc = shortCity();
  SimulationFaults f;
  f.dropouts = {{kFaultStart, kFaultStart + len}};
  EventLog log;
  const RunRecord rec = run(sc, f, log);
  expectCollisionFree(rec);
  for (const auto& o : rec.observations) {
    const double t = secondsBetween(rec.start, o.stamp);
    EXPECT_FALSE(t >= kFaultStart && t < kFaultStart + len) << "observation at t = " << t << " s";
  }
  // Reported: the target is declared lost exactly when the gap passes target_lost_timeout.
  const double timeout = sc.chase.pipeline.target_lost_timeout;
  if (len > timeout) {
    ASSERT_EQ(log.lost.size(), 1u);
    const double last_obs = kFaultStart - 1.0 / sc.simulation.observation_rate;
    EXPECT_NEAR(log.lost[0], last_obs + timeout, sc.simulation.harness.dt + 1e-9);
    ASSERT_EQ(log.reacquired.size(), 1u);
    EXPECT_NEAR(log.reacquired[0], kFaultStart + len, sc.simulation.harness.dt + 1e-9);
  } else {
    EXPECT_TRUE(log.lost.empty()) << "lost at " << log.lost[0];
  }
  expectNormalAfter(sc, rec, kFaultStart + len + kRecoveryDelay);
}

INSTANTIATE_TEST_SUITE_P(Faults, Dropout, ::testing::Values(0.5, 2.0, 5.0));

// ---------------------------------------------------------------- outliers and NaN

TEST(Faults, FiveMetreOutlierIsRejectedAndDoesNotPullTheForecast) {
  const Scenario& sc = shortCity();
  const mrpt::math::TPoint3D jump{5.0, 0.0, 0.0};
  SimulationFaults f;
  f.outliers = {{kFaultStart, jump}};
  EventLog log;
  const RunRecord rec = run(sc, f, log);
  expectCollisionFree(rec);
  // The outlier was fed to the pipeline (it is in the record) ...
  int fed = 0;
  for (const auto& o : rec.observations)
    fed += o.position.distanceTo(sc.target.position(secondsBetween(rec.start, o.stamp))) > 4.0;
  EXPECT_EQ(fed, 1);
  // ... and no replan, from the outlier on, forecast the target near it.
  expectNormalAfter(sc, rec, kFaultStart);
  EXPECT_TRUE(log.failed.empty());

  // Reported by the pipeline: addObservation() rejects it and counts it.
  ChasePipeline p(*sc.collision, *sc.visibility, sc.via_points, sc.chase);
  const Timestamp t0 = timestampFromSeconds(100);
  ChaserState s;
  s.position = {-12.5, 9.0, 1.5};
  p.reset(t0, s);
  const mrpt::math::TPoint3D x{-12.5, 11.5, 0.3};
  ASSERT_TRUE(p.addObservation({addSeconds(t0, 0.0), x}));
  ASSERT_TRUE(p.addObservation({addSeconds(t0, 0.1), x}));
  EXPECT_FALSE(p.addObservation({addSeconds(t0, 0.2), x + jump}));
  EXPECT_EQ(p.rejectedObservations(), 1u);
  EXPECT_TRUE(p.addObservation({addSeconds(t0, 0.3), x}));
  EXPECT_EQ(p.observations().size(), 3u);
}

TEST(Faults, NanObservationsAreRejectedAndTheChaseResumes) {
  const Scenario& sc = shortCity();
  SimulationFaults f;
  f.nan_observations = {{kFaultStart, kFaultStart + 2.0}};
  EventLog log;
  const RunRecord rec = run(sc, f, log);
  expectCollisionFree(rec);
  int nan = 0;
  for (const auto& o : rec.observations) nan += !std::isfinite(o.position.x);
  EXPECT_EQ(nan, 20);  // 2 s at 10 Hz were fed as NaN
  EXPECT_TRUE(log.lost.empty());
  expectNormalAfter(sc, rec, kFaultStart + 2.0 + kRecoveryDelay);

  ChasePipeline p(*sc.collision, *sc.visibility, sc.via_points, sc.chase);
  const Timestamp t0 = timestampFromSeconds(100);
  p.reset(t0, ChaserState{});
  const double nan_v = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(p.addObservation({t0, {nan_v, 0, 0}}));
  EXPECT_FALSE(p.addObservation({t0, {0, std::numeric_limits<double>::infinity(), 0}}));
  EXPECT_EQ(p.rejectedObservations(), 2u);
  EXPECT_TRUE(p.observations().empty());
}

// ---------------------------------------------------------------- teleport

TEST(Faults, TeleportingTargetIsAcceptedAfterConfirmationAndFollowed) {
  // The target skips 8 s of its route at t = 8 s: a 3.8 m jump past its first via-point.
  Scenario sc = shortCity();
  constexpr double kSkip = 8.0, kJumpAt = kFaultStart, kJumpDt = 0.01;
  const PiecewiseLinearTrajectory orig = sc.target;
  std::vector<double> tt;
  std::vector<mrpt::math::TPoint3D> pp;
  for (double t = orig.startTime(); t <= kJumpAt; t += 0.05)
    tt.push_back(t), pp.push_back(orig.position(t));
  for (double t = kJumpAt + kJumpDt; t + kSkip <= orig.endTime(); t += 0.05)
    tt.push_back(t), pp.push_back(orig.position(t + kSkip));
  sc.target = PiecewiseLinearTrajectory(tt, pp);
  const double jump = orig.position(kJumpAt).distanceTo(orig.position(kJumpAt + kSkip));
  ASSERT_GT(jump, sc.chase.pipeline.outlier_margin + 1.0);
  EventLog log;
  const RunRecord rec = run(sc, {}, log);
  expectCollisionFree(rec);
  // Reported: the new position is taken once teleport_confirmations consistent jumps arrived,
  // which forces a prediction from the new position.
  const double confirm = sc.chase.pipeline.teleport_confirmations / sc.simulation.observation_rate;
  bool repredicted = false;
  for (const auto& r : rec.replans)
    if (r.t > kJumpAt && r.t <= kJumpAt + confirm + 2 * sc.simulation.harness.dt &&
        r.new_prediction)
      repredicted = true;
  EXPECT_TRUE(repredicted);
  expectNormalAfter(sc, rec, kJumpAt + kRecoveryDelay);

  // At the pipeline level: two jumped observations are rejected, the third confirms the jump.
  ChasePipeline p(*sc.collision, *sc.visibility, sc.via_points, sc.chase);
  const Timestamp t0 = timestampFromSeconds(100);
  p.reset(t0, ChaserState{});
  const mrpt::math::TPoint3D a{-12.5, 11.5, 0.3}, b{-12.5, 4.0, 0.3};
  ASSERT_TRUE(p.addObservation({t0, a}));
  ASSERT_EQ(sc.chase.pipeline.teleport_confirmations, 3);
  EXPECT_FALSE(p.addObservation({addSeconds(t0, 0.1), b}));
  EXPECT_FALSE(p.addObservation({addSeconds(t0, 0.2), b}));
  EXPECT_TRUE(p.addObservation({addSeconds(t0, 0.3), b}));
  ASSERT_EQ(p.observations().size(), 3u);
  EXPECT_EQ(p.observations().front().position, b);
  EXPECT_EQ(p.viaPointIndex(), 0u);  // still on its way to the first via-point (-12.5 2.2)
  // A jump past the first via-point onto the leg to the second: the first is taken as passed.
  const mrpt::math::TPoint3D c{-9.0, 2.2, 0.3};
  for (int i = 4; i <= 6; ++i) p.addObservation({addSeconds(t0, 0.1 * i), c});
  EXPECT_EQ(p.observations().back().position, c);
  EXPECT_EQ(p.viaPointIndex(), 1u);
}

// ---------------------------------------------------------------- solver failures

TEST(Faults, ReplansOverTheirTimeBudgetFallBackAndTheChaseResumes) {
  const Scenario& sc = shortCity();
  constexpr double kLen = 3.0;
  SimulationFaults f;
  f.stage_failures = {{kFaultStart, kFaultStart + kLen}};
  EventLog log;
  const RunRecord rec = run(sc, f, log);
  expectCollisionFree(rec);
  // Reported: every replan in the window failed with the budget status and engaged a fallback,
  // the first one keeping the last plan (it is still clear), later ones braking once it ran out.
  int in_window = 0;
  for (const auto& r : rec.replans) {
    if (r.t < kFaultStart || r.t >= kFaultStart + kLen) continue;
    ++in_window;
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.fallback, ReplanFallback::kNone) << r.message;
    EXPECT_EQ(r.status, ReplanStatus::kInjectedFault) << r.message;
  }
  EXPECT_GE(in_window, static_cast<int>(kLen / sc.chase.pipeline.replan_period) - 1);
  EXPECT_EQ(log.failedIn(kFaultStart, kFaultStart + kLen), in_window);
  ASSERT_FALSE(log.fallback_kind.empty());
  EXPECT_EQ(log.fallback_kind.front(), StepReport::Fallback::kKeepLastPlan);
  EXPECT_EQ(log.failedIn(kFaultStart + kLen, 1e9), 0);
  expectNormalAfter(sc, rec, kFaultStart + kLen + kRecoveryDelay);
}

/// Every replan failed with `status` and engaged a fallback; no plan was ever adopted, so the
/// chaser hovered, collision-free, where it started.
void expectEveryReplanFailedInPlace(const RunRecord& rec, const EventLog& log,
                                    ReplanStatus status) {
  expectCollisionFree(rec);
  ASSERT_FALSE(rec.replans.empty());
  for (const auto& r : rec.replans) {
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.fallback, ReplanFallback::kNone) << r.message;
    EXPECT_EQ(r.status, status) << r.message;
  }
  EXPECT_EQ(log.failed_status, std::vector<ReplanStatus>(rec.replans.size(), status));
  EXPECT_EQ(log.failed.size(), rec.replans.size());
  EXPECT_EQ(log.fallbacks.size(), rec.replans.size());
  EXPECT_NEAR(computeMetrics(rec).flight_distance_m, 0.0, 1e-9);
}

TEST(Faults, WallClockBudgetThatNoReplanMeetsKeepsTheChaserSafeInPlace) {
  Scenario sc = shortCity();
  sc.chase.pipeline.enforce_time_budget = true;
  sc.chase.pipeline.time_budget = 1e-7;  // [s] no replan can finish in 0.1 us
  sc.simulation.duration = 4.0;
  EventLog log;
  expectEveryReplanFailedInPlace(run(sc, {}, log), log, ReplanStatus::kOverTimeBudget);
}

TEST(Faults, SmootherThatCannotConvergeIsReportedAndTheChaserStaysSafe) {
  // One active-set change, one AL iteration of one Ceres step: the corridor QP is never solved.
  Scenario sc = shortCity();
  sc.chase.smoother.method = SmootherOptions::Method::kActiveSet;
  sc.chase.smoother.max_active_set_iterations = 1;
  sc.chase.smoother.max_al_iterations = 1;
  sc.chase.smoother.max_ceres_iterations = 1;
  sc.simulation.duration = 6.0;
  EventLog log;
  expectEveryReplanFailedInPlace(run(sc, {}, log), log, ReplanStatus::kSmootherFailed);
}

// ---------------------------------------------------------------- start too close

TEST(Faults, ChaserStartingInsideRSafeGetsOutAndChases) {
  Scenario sc = shortCity();
  // Start 1.5 m up, 0.15 m from the building face nearest to the target's route in its first
  // 5 s (searched along +-x and +-y from points of the route).
  const double r_safe = sc.chase.preplanner.r_safe;
  constexpr double kStartClearance = 0.15;
  mrpt::math::TPoint3D start{0, 0, -1};
  double nearest = 1e9;
  for (double t = 0; t <= 5.0; t += 0.5)
    for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const auto t0 = sc.target.position(sc.target.startTime() + t);
      mrpt::math::TPoint3D q{t0.x, t0.y, 1.5};
      double d = 0;
      for (; d < 6 && sc.collision->contains(q) && sc.collision->distance(q) > kStartClearance;
           d += 0.01)
        q.x += 0.01 * dx, q.y += 0.01 * dy;
      if (sc.collision->contains(q) && sc.collision->distance(q) <= kStartClearance && d < nearest)
        nearest = d, start = q;
    }
  const double phi0 = sc.collision->distance(start);
  ASSERT_GT(phi0, 0.0);
  ASSERT_LT(phi0, r_safe) << "no building face near the target's start";
  sc.simulation.harness.chaser_start =
      std::to_string(start.x) + " " + std::to_string(start.y) + " " + std::to_string(start.z);
  EventLog log;
  const RunRecord rec = run(sc, {}, log);
  expectCollisionFree(rec);
  // Reported: the preplanner refused the unsafe start and the pipeline escaped up the gradient.
  ASSERT_FALSE(rec.replans.empty());
  EXPECT_EQ(rec.replans.front().status, ReplanStatus::kPreplanFailed)
      << rec.replans.front().message;
  EXPECT_EQ(rec.replans.front().fallback, ReplanFallback::kEscape) << rec.replans.front().message;
  ASSERT_FALSE(log.fallback_kind.empty());
  EXPECT_EQ(log.fallback_kind.front(), StepReport::Fallback::kEscape);
  constexpr double kClearanceSlack = 0.02;  // [m] it never went closer than it started
  EXPECT_GE(computeMetrics(rec).min_clearance_m, phi0 - kClearanceSlack);
  // It left the unsafe zone within a few seconds and chased normally afterwards.
  double t_safe = -1;
  for (const auto& s : rec.samples)
    if (s.phi_chaser >= r_safe) {
      t_safe = s.t;
      break;
    }
  ASSERT_GE(t_safe, 0.0) << "the chaser never reached r_safe clearance";
  EXPECT_LT(t_safe, 3.0);
  expectNormalAfter(sc, rec, t_safe + kRecoveryDelay);
}

// ---------------------------------------------------------------- map change

TEST(Faults, ObstacleAddedOnThePlannedPathIsAvoided) {
  const Scenario& sc = shortCity();
  // Where the undisturbed chaser is 1.5 s after the change: a 0.6 m cube is added there.
  constexpr double kChange = 10.0, kAhead = 1.5, kHalf = 0.3;
  const RunRecord nominal = simulate(sc);
  const auto at = [&](const RunRecord& r, double t) {
    for (const auto& s : r.samples)
      if (s.t >= t - 1e-9) return s.chaser;
    return r.samples.back().chaser;
  };
  const mrpt::math::TPoint3D c = at(nominal, kChange + kAhead);
  ASSERT_GT(at(nominal, kChange).distanceTo(c), kHalf * std::sqrt(3.0) + 0.3)
      << "the chaser is too slow here";
  OccupancyGrid changed = sc.collision_grid;
  const GridGeometry& g = changed.geometry();
  int added = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto p = g.cellCenter(i, j, k);
        if (std::abs(p.x - c.x) <= kHalf && std::abs(p.y - c.y) <= kHalf &&
            std::abs(p.z - c.z) <= kHalf) {
          added += changed.cell(i, j, k) != OccupancyGrid::kOccupied;
          changed.setCell(i, j, k, OccupancyGrid::kOccupied);
        }
      }
  ASSERT_GT(added, 100);
  SimulationFaults f;
  f.map_change_time = kChange;
  f.changed_collision = std::make_shared<const Esdf>(Esdf::compute(changed));
  // The nominal run would fly into it.
  double nominal_min = 1e9;
  for (const auto& s : nominal.samples)
    if (s.t >= kChange)
      nominal_min = std::min(nominal_min, f.changed_collision->distance(s.chaser));
  ASSERT_LE(nominal_min, 0.0);
  EventLog log;
  const RunRecord rec = run(sc, f, log);
  expectCollisionFree(rec);  // samples after kChange are measured on the changed field
  for (const auto& s : rec.samples)
    if (s.t >= kChange) {
      EXPECT_GT(f.changed_collision->distance(s.chaser), 0.0) << "t = " << s.t;
    }
  // Reported: the plan that crossed the new obstacle was dropped (fallback), or a new plan
  // adopted at once routed around it.
  bool reacted = false;
  for (double t : log.fallbacks) reacted |= t >= kChange && t < kChange + kAhead;
  for (const auto& r : rec.replans) reacted |= r.t >= kChange && r.t < kChange + kAhead && r.ok;
  EXPECT_TRUE(reacted);
  expectNormalAfter(sc, rec, kChange + kRecoveryDelay);
}

// ---------------------------------------------------------------- synthetic worlds

/// A scenario on a primitive world written to a temporary file, with the planner defaults.
Scenario syntheticScenario(const std::string& name, const std::string& world,
                           const std::string& target, const std::string& extra = "") {
  const std::string dir = ::testing::TempDir() + "/faults_" + name;
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/world.ini") << world;
  std::ofstream(dir + "/scenario.ini")
      << "[include]\nfiles = " << CINECHASER_SOURCE_DIR << "/config/planner.ini\n"
      << "[world]\nsource = primitives\npath = world.ini\n"
      << "[world.collision]\nresolution = 0.1\n"
      << "[world.visibility]\nresolution = 0.1\n"
      << "[target]\ntype = scripted\n"
      << target << "\n"
      << "[simulation]\ndt = 0.05\ntail = 2\nobservation_rate = 10\nseed = 3\n"
      << extra;
  return loadScenario(dir + "/scenario.ini");
}

TEST(Faults, TargetWalkingThroughAnObstacleIsReportedAndTheChaseResumes) {
  // A 2 m thick wall the target walks through (a door the map does not know).
  const Scenario sc = syntheticScenario(
      "wall",
      "[bounds]\nmin = -11 -5 -0.2\nmax = 11 5 5\n"
      "[ground]\ntype = ground\nz = 0\nthickness = 0.2\nmin = -11 -5\nmax = 11 5\n"
      "[wall]\ntype = box\ncenter = 0 0\nsize = 2 4\nheight = 2\n",
      "waypoints = -7 0 0.3; 7 0 0.3\nspeed = 0.5\n");
  // Inside the wall from t = 12 s to t = 16 s.
  constexpr double kIn = 12.0, kOut = 16.0;
  ASSERT_LT(sc.collision->distance(sc.target.position(0.5 * (kIn + kOut))), 0.0);
  // Found before the run: a warning naming the share of the path inside obstacles.
  ASSERT_EQ(sc.warnings.size(), 1u);
  EXPECT_NE(sc.warnings[0].find("the target's path lies inside obstacles for 1"), std::string::npos)
      << sc.warnings[0];
  EventLog log;
  const RunRecord rec = run(sc, {}, log);
  expectCollisionFree(rec);
  expectNormalAfter(sc, rec, kOut + kRecoveryDelay);

  // Reported by the pipeline: observations inside the obstacle give a prediction warning saying so.
  ChasePipeline p(*sc.collision, *sc.visibility, sc.via_points, sc.chase);
  const Timestamp t0 = timestampFromSeconds(100);
  ChaserState s;
  s.position = {-2.5, 0.0, 2.8};
  p.reset(t0, s);
  for (int i = 0; i <= 40; ++i)
    p.addObservation({addSeconds(t0, 0.1 * i), sc.target.position(kIn + 0.1 * i)});
  const StepReport rep = p.step(addSeconds(t0, 4.0));
  ASSERT_TRUE(rep.prediction.has_value());
  EXPECT_TRUE(rep.prediction->hasWarning(PredictionWarningCode::kObservationInObstacle))
      << toString(rep.prediction->status) << ": " << rep.prediction->message;
}

TEST(Faults, NoFeasibleViewpointForSeveralReplansHoldsSafelyAndResumes) {
  // The target rides a lift to 13.5 m, above max_altitude + relaxed_d_u (no viewpoint can
  // exist), waits there, and comes back down. A tower stands beside the lift.
  const Scenario sc = syntheticScenario(
      "lift",
      "[bounds]\nmin = -10 -5 -0.2\nmax = 10 5 14.6\n"
      "[ground]\ntype = ground\nz = 0\nthickness = 0.2\nmin = -10 -5\nmax = 10 5\n"
      "[tower]\ntype = box\ncenter = 0 2.6\nsize = 2 1.6\nheight = 8\n",
      "waypoints = -6 0 0.3; -1 0 0.3; -1 0 13.5; -1 0 0.3; 6 0 0.3\nspeed = 1.0\npauses = 0 0 4 0 "
      "0\n");
  const auto& pre = sc.chase.preplanner;
  ASSERT_GT(13.5, pre.max_altitude + pre.relaxed_d_u + pre.r_safe);
  EventLog log;
  const RunRecord rec = run(sc, {}, log);
  expectCollisionFree(rec);
  // Reported: several consecutive replans failed in the preplanner and engaged a fallback.
  int run_len = 0, longest = 0;
  for (const auto& r : rec.replans) {
    const bool pre_fail = !r.ok && r.status == ReplanStatus::kPreplanFailed;
    run_len = pre_fail ? run_len + 1 : 0;
    longest = std::max(longest, run_len);
    if (pre_fail) {
      EXPECT_NE(r.fallback, ReplanFallback::kNone) << r.message;
    }
  }
  EXPECT_GE(longest, 5);
  // Down again at t = 5 + 13.2 + 4 + 13.2 = 35.4 s, then 7 m to go.
  const double t_down = 5.0 + 2 * 13.2 + 4.0;
  expectNormalAfter(sc, rec, t_down + kRecoveryDelay);
}

}  // namespace
}  // namespace cinechaser
