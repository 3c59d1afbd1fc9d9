#include <cinechaser/pipeline/ChasePipeline.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace cinechaser {
namespace {

constexpr double kContinuity = 1e-6;  // [m, m/s, m/s^2] state jump allowed at a replan
constexpr double kDt = 0.05;          // [s] test loop step

/// A 0.1 m grid of nx x ny x nz cells from `min`, with the cells whose centre `occupied` holds.
OccupancyGrid gridOf(const mrpt::math::TPoint3D& min, int nx, int ny, int nz,
                     const std::function<bool(const mrpt::math::TPoint3D&)>& occupied) {
  GridGeometry g;
  g.min = min;
  g.resolution = 0.1;
  g.nx = nx, g.ny = ny, g.nz = nz;
  OccupancyGrid grid(g);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (occupied(g.cellCenter(i, j, k))) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
  return grid;
}

/// A grid and its ESDF.
struct World {
  OccupancyGrid grid;
  Esdf esdf;
  explicit World(OccupancyGrid g) : grid(std::move(g)), esdf(Esdf::compute(grid)) {}
};

// 20 m x 12 m x 4 m open world with a floor and one 2 m wide, 2.5 m high block.
const World& world() {
  static const World w(gridOf({-2, -6, -0.2}, 220, 120, 42, [](const mrpt::math::TPoint3D& c) {
    const bool block = c.x > 8 && c.x < 10 && c.y > 1 && c.y < 3 && c.z < 2.5;
    return c.z < 0 || block;
  }));
  return w;
}

ChaseOptions testOptions() {
  ChaseOptions o;
  o.prediction.planar = true;
  o.preplanner.elevation_max = 40 * M_PI / 180;
  o.preplanner.keep_graph = false;
  o.preplanner.max_altitude = 3.5;
  o.pipeline.enforce_time_budget = false;  // results must not depend on the machine's speed
  return o;
}

Timestamp t0() { return timestampFromSeconds(1000.0); }

// Target moving along +x at 0.5 m/s at z = 0.3.
mrpt::math::TPoint3D targetAt(double t) { return {0.5 * t, 0.0, 0.3}; }

ChaserState startState() {
  ChaserState s;
  s.position = Eigen::Vector3d(-2.0 + 0.2, 0.0, 1.5);
  return s;
}

TEST(ChasePipeline, RejectsBadObservations) {
  ChasePipeline p(world().esdf, world().esdf, {{15, 0, 0.3}}, testOptions());
  p.reset(t0(), startState());
  EXPECT_TRUE(p.addObservation({t0(), {0, 0, 0.3}}));
  EXPECT_FALSE(p.addObservation({addSeconds(t0(), 0.1), {std::nan(""), 0, 0.3}}));
  EXPECT_FALSE(p.addObservation({t0(), {0, 0, 0.3}}));                   // not newer
  EXPECT_FALSE(p.addObservation({addSeconds(t0(), 0.2), {6, 0, 0.3}}));  // 6 m in 0.2 s: outlier
  EXPECT_TRUE(p.addObservation({addSeconds(t0(), 0.3), {0.15, 0, 0.3}}));
  EXPECT_EQ(p.rejectedObservations(), 3u);
  EXPECT_EQ(p.observations().size(), 2u);
}

TEST(ChasePipeline, ConsistentJumpIsAcceptedAfterConfirmations) {
  ChaseOptions o = testOptions();
  o.pipeline.teleport_confirmations = 3;
  ChasePipeline p(world().esdf, world().esdf, {{15, 0, 0.3}}, o);
  p.reset(t0(), startState());
  ASSERT_TRUE(p.addObservation({t0(), {0, 0, 0.3}}));
  EXPECT_FALSE(p.addObservation({addSeconds(t0(), 0.1), {8, 0, 0.3}}));
  EXPECT_FALSE(p.addObservation({addSeconds(t0(), 0.2), {8.05, 0, 0.3}}));
  EXPECT_TRUE(p.addObservation({addSeconds(t0(), 0.3), {8.1, 0, 0.3}}));
  ASSERT_EQ(p.observations().size(), 3u);
  EXPECT_NEAR(p.observations().front().position.x, 8.0, 1e-12);
}

TEST(ChasePipeline, ViaPointAdvancesWithinDelta) {
  ChasePipeline p(world().esdf, world().esdf, {{1, 0, 0.3}, {15, 0, 0.3}}, testOptions());
  p.reset(t0(), startState());
  p.addObservation({t0(), {0, 0, 0.3}});
  EXPECT_EQ(p.viaPointIndex(), 0u);
  p.addObservation({addSeconds(t0(), 1.0), {0.55, 0, 0.3}});  // 0.45 m from g_1 (delta 0.5)
  EXPECT_EQ(p.viaPointIndex(), 1u);
}

// Runs the loop with exact tracking; returns the minimum clearance of the reference.
struct LoopStats {
  int replans = 0, adopted = 0, fallbacks = 0, predictions = 0;
  double min_clearance = std::numeric_limits<double>::infinity();
  double max_jump = 0;
};

LoopStats runLoop(ChasePipeline& p, double duration) {
  LoopStats s;
  p.reset(t0(), startState());
  for (double t = 0; t <= duration + 1e-9; t += kDt) {
    const Timestamp now = addSeconds(t0(), t);
    if (std::fmod(t + 1e-9, 0.1) < kDt) p.addObservation({now, targetAt(t)});
    const ChaserState before = p.reference(now);
    const StepReport r = p.step(now);
    const ChaserState after = p.reference(now);
    if (r.replanned) ++s.replans;
    if (r.adopted) {
      ++s.adopted;
      s.max_jump = std::max({s.max_jump, (before.position - after.position).norm(),
                             (before.velocity - after.velocity).norm(),
                             (before.acceleration - after.acceleration).norm()});
    }
    if (r.fallback != StepReport::Fallback::kNone) ++s.fallbacks;
    if (r.new_prediction) ++s.predictions;
    const auto& x = after.position;
    s.min_clearance = std::min(s.min_clearance, world().esdf.distance({x.x(), x.y(), x.z()}));
  }
  return s;
}

TEST(ChasePipeline, ChasesAndReplansContinuously) {
  ChasePipeline p(world().esdf, world().esdf, {{7, 0, 0.3}, {15, 0, 0.3}}, testOptions());
  const LoopStats s = runLoop(p, 16.0);
  EXPECT_GE(s.replans, 60);  // >= 5 Hz over 16 s minus start-up
  EXPECT_GE(s.adopted, s.replans * 9 / 10);
  EXPECT_GE(s.predictions, 10);
  EXPECT_GT(s.min_clearance, 0.2);
  EXPECT_LE(s.max_jump, kContinuity);  // each replan starts from the reference state
  // The chaser followed: it ends within d_u of the target.
  const auto x = p.reference(addSeconds(t0(), 16.0)).position;
  const auto tp = targetAt(16.0);
  EXPECT_LT((Eigen::Vector3d(tp.x, tp.y, tp.z) - x).norm(), 4.5);
}

// Every forecast of a 16 s chase of a target walking along +x at y = 0.8 m, past the block's
// face at y = 1 m, where the forecast's obstacle term is active.
std::vector<PredictionResult> forecastsPastTheBlock(const ChaseOptions& o) {
  ChasePipeline p(world().esdf, world().esdf, {{15, 0.8, 0.3}}, o);
  p.reset(t0(), startState());
  std::vector<PredictionResult> out;
  for (double t = 0; t <= 16.0; t += kDt) {
    const Timestamp now = addSeconds(t0(), t);
    if (std::fmod(t + 1e-9, 0.1) < kDt) p.addObservation({now, {0.5 * t, 0.8, 0.3}});
    StepReport r = p.step(now);
    if (r.prediction) out.push_back(std::move(*r.prediction));
  }
  return out;
}

// Largest distance between two runs' forecasts over the horizon (infinite when they differ in
// number or one is unusable).
double forecastDifference(const std::vector<PredictionResult>& a,
                          const std::vector<PredictionResult>& b, double horizon) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a[i].usable() || !b[i].usable()) return std::numeric_limits<double>::infinity();
    for (double s = 0; s <= horizon + 1e-9; s += 0.1) {
      const auto pa = a[i].positionAt(addSeconds(a[i].reference_time, s));
      const auto pb = b[i].positionAt(addSeconds(b[i].reference_time, s));
      d = std::max(d, (pa - pb).norm());
    }
  }
  return d;
}

TEST(ChasePipeline, WithoutTheTimeBudgetTheForecastDoesNotDependOnTheWallClock) {
  ChaseOptions o = testOptions();
  ASSERT_FALSE(o.pipeline.enforce_time_budget);
  const auto reference = forecastsPastTheBlock(o);
  ASSERT_GE(reference.size(), 4u);
  // A wall-clock limit no solve can keep: without the time budget it is not applied.
  o.prediction.max_solve_time = 1e-9;
  EXPECT_EQ(forecastDifference(reference, forecastsPastTheBlock(o), o.prediction.horizon), 0.0);
  // With the time budget the same limit stops the solves early, so the comparison above can
  // fail.
  o.pipeline.enforce_time_budget = true;
  EXPECT_GT(forecastDifference(reference, forecastsPastTheBlock(o), o.prediction.horizon), 1e-6);
}

TEST(ChasePipeline, BudgetLimitedPreplansAreAdoptedNotFallenBackFrom) {
  // A deterministic work budget of a third of what an exact preplan needs at a 0.2 m lattice
  // (the median over an unlimited run): the preplanner returns its best path with a proven gap
  // where the budget stops it, and the pipeline flies it.
  ChaseOptions o = testOptions();
  o.preplanner.resolution = 0.2;
  std::vector<double> work;
  {
    ChasePipeline p(world().esdf, world().esdf, {{7, 0, 0.3}, {15, 0, 0.3}}, o);
    p.reset(t0(), startState());
    for (double t = 0; t <= 8.0 + 1e-9; t += kDt) {
      const Timestamp now = addSeconds(t0(), t);
      if (std::fmod(t + 1e-9, 0.1) < kDt) p.addObservation({now, targetAt(t)});
      const StepReport r = p.step(now);
      if (r.preplan && r.preplan->usable())
        work.push_back(static_cast<double>(r.preplan->timings.work));
    }
  }
  ASSERT_GE(work.size(), 30u);
  std::sort(work.begin(), work.end());
  o.preplanner.work_budget = static_cast<int>(work[work.size() / 2] / 3);
  ChasePipeline p(world().esdf, world().esdf, {{7, 0, 0.3}, {15, 0, 0.3}}, o);
  p.reset(t0(), startState());
  int replans = 0, limited = 0, limited_adopted = 0, fallbacks = 0;
  for (double t = 0; t <= 8.0 + 1e-9; t += kDt) {
    const Timestamp now = addSeconds(t0(), t);
    if (std::fmod(t + 1e-9, 0.1) < kDt) p.addObservation({now, targetAt(t)});
    const StepReport r = p.step(now);
    if (r.fallback != StepReport::Fallback::kNone) ++fallbacks;
    if (!r.replanned || !r.preplan) continue;
    ++replans;
    if (!r.preplan->budget_limited || !r.preplan->usable()) continue;
    ++limited;
    EXPECT_GE(r.preplan->gap(), 0.0);
    EXPECT_LE(r.preplan->lower_bound, r.preplan->cost);
    if (r.adopted) ++limited_adopted;
  }
  EXPECT_GE(replans, 30);
  EXPECT_GE(limited, replans / 3) << "the budget should stop many searches";
  EXPECT_GE(limited_adopted, limited * 9 / 10);
  EXPECT_EQ(fallbacks, 0);
}

/// Runs the loop with the target at target(t); calls visit(now, report, pipeline) after each
/// step and returns the longest contiguous time [s] the observed aim point was out of the image
/// of the reference, counted from `count_from` [s].
double runFramed(ChasePipeline& p, double duration,
                 const std::function<mrpt::math::TPoint3D(double)>& target,
                 const std::function<void(Timestamp, const StepReport&)>& visit,
                 double count_from = 0.0) {
  const CameraOptions& cam = p.options().camera;
  ChaserState start = startState();
  start.pitch = cam.pitch_down;  // a gimbal starts at pitch_down, as in the simulator
  p.reset(t0(), start);
  double out = 0, longest = 0;
  for (double t = 0; t <= duration + 1e-9; t += kDt) {
    const Timestamp now = addSeconds(t0(), t);
    if (std::fmod(t + 1e-9, 0.1) < kDt) p.addObservation({now, target(t)});
    const StepReport r = p.step(now);
    visit(now, r);
    const ChaserState s = p.reference(now);
    const bool in =
        inFieldOfView(cam, toTPoint(s.position), s.yaw, cam.pitchOf(s.pitch), target(t));
    out = in || t < count_from ? 0.0 : out + kDt;
    longest = std::max(longest, out);
  }
  return longest;
}

/// Samples of an adopted plan every kDt over the horizon whose forecast aim point is outside
/// the image (margin 0); `samples` counts the samples checked.
int framingViolations(const ChasePipeline& p, Timestamp now, const StepReport& r,
                      std::size_t& samples) {
  const CameraOptions& cam = p.options().camera;
  const auto& sm = *r.smoothing;
  int bad = 0;
  for (double s = 0; s <= sm.trajectory.endTime() + 1e-9; s += kDt) {
    const Eigen::Vector3d x = sm.trajectory.derivative(s, 0);
    const double pitch = cam.pitchOf(sm.pitch.empty() ? 0.0 : sm.pitch.yaw(s));
    auto aim = p.prediction()->positionAt(addSeconds(now, s));
    aim.z += p.options().pipeline.target_height;
    if (!inFieldOfView(cam, toTPoint(x), sm.yaw.yaw(s), pitch, aim)) ++bad;
    ++samples;
  }
  return bad;
}

TEST(ChaseFraming, EverySampleOfAPlanKeepsTheForecastAimPointInTheImage) {
  for (const bool gimbal : {false, true}) {
    ChaseOptions o = testOptions();
    o.camera.gimbal = gimbal;
    ChasePipeline p(world().esdf, world().esdf, {{7, 0, 0.3}, {15, 0, 0.3}}, o);
    std::size_t plans = 0, samples = 0;
    int bad = 0;
    runFramed(p, 16.0, targetAt, [&](Timestamp now, const StepReport& r) {
      if (!r.adopted || r.preplan->status != PreplanStatus::kOptimal) return;
      ++plans;
      bad += framingViolations(p, now, r, samples);
    });
    EXPECT_GE(plans, 60u) << "gimbal " << gimbal;
    EXPECT_EQ(bad, 0) << "of " << samples << " samples, gimbal " << gimbal;
  }
}

// A target that stops at the via-point (6, 0, 0.3) for 4 s, as the Table I targets do at theirs,
// moving at 0.75 m/s (run D) along +x before and after.
mrpt::math::TPoint3D stoppingTarget(double t) {
  constexpr double kSpeed = 0.75, kStop = 6.0 / kSpeed, kPause = 4.0;  // [m/s], [s], [s]
  const double moving = t < kStop ? t : std::max(kStop, t - kPause);
  return {kSpeed * moving, 0.0, 0.3};
}

TEST(ChaseFraming, EverySampleOfAPlanKeepsItsAimPointInTheImageWhenTheTargetStops) {
  // The plans made against the forecast (not recovering) keep it in the image at every sample
  // also round a stop, where the forecast and the target part.
  ChasePipeline p(world().esdf, world().esdf, {{6, 0, 0.3}, {15, 0, 0.3}}, testOptions());
  std::size_t plans = 0, samples = 0;
  int bad = 0;
  runFramed(p, 20.0, stoppingTarget, [&](Timestamp now, const StepReport& r) {
    if (!r.adopted || r.recovering || r.preplan->status != PreplanStatus::kOptimal) return;
    ++plans;
    bad += framingViolations(p, now, r, samples);
  });
  EXPECT_GE(plans, 60u);
  EXPECT_EQ(bad, 0) << "of " << samples << " samples";
}

// The target heads for the via-point at +x, then at t = kSwerve turns back and runs under the
// chaser at 2.5 m/s: the forecast (towards the via-point) is wrong and the aim point leaves the
// image.
constexpr double kSwerve = 6.0;
mrpt::math::TPoint3D swervingTarget(double t) {
  if (t <= kSwerve) return targetAt(t);
  const auto p = targetAt(kSwerve);
  return {p.x - 2.5 * (t - kSwerve), p.y + 0.5 * (t - kSwerve), p.z};
}

TEST(ChaseFraming, TargetSwervingOffItsForecastIsBackInFrameSoon) {
  // Recovery must bring it back within kMaxOutOfFrame (the paper's cost, without recovery,
  // takes 1.1 s here).
  constexpr double kMaxOutOfFrame = 0.5;
  ChasePipeline p(world().esdf, world().esdf, {{15, 0, 0.3}}, testOptions());
  int events = 0;
  const double longest = runFramed(
      p, 14.0, swervingTarget,
      [&](Timestamp, const StepReport& r) { events += r.recovery_started; }, kSwerve);
  EXPECT_GE(events, 1) << "the swerve should take the target out of the image";
  EXPECT_LE(longest, kMaxOutOfFrame);
}

// A target running at 1.5 m/s along +x that stops dead at x = 9 m for 6 s.
mrpt::math::TPoint3D haltingTarget(double t) {
  constexpr double kSpeed = 1.5, kStop = 9.0 / kSpeed, kPause = 6.0;  // [m/s], [s], [s]
  const double moving = t < kStop ? t : std::max(kStop, t - kPause);
  return {kSpeed * moving, 0.0, 0.3};
}

TEST(ChaseFraming, TargetStoppingDeadStaysInFrameWhenRecoveryAllowsForBraking) {
  // The chaser closes in at the target's speed when it stops; the forecast goes on. Recovery
  // started at the image edge leaves the replan too little room to brake and the target below
  // the image; started where braking at recovery_deceleration would leave the depression
  // window, it keeps the target in frame.
  auto outOfFrame = [](double deceleration, int& events) {
    ChaseOptions o = testOptions();
    o.pipeline.recovery_deceleration = deceleration;
    ChasePipeline p(world().esdf, world().esdf, {{9, 0, 0.3}, {18, 0, 0.3}}, o);
    events = 0;
    double out = 0;
    const CameraOptions& cam = p.options().camera;
    runFramed(p, 14.0, haltingTarget, [&](Timestamp now, const StepReport& r) {
      events += r.recovery_started;
      const ChaserState s = p.reference(now);
      const double t = secondsBetween(t0(), now);
      if (!inFieldOfView(cam, toTPoint(s.position), s.yaw, cam.pitchOf(s.pitch), haltingTarget(t)))
        out += kDt;
    });
    return out;
  };
  int at_edge_events = 0, braking_events = 0;
  const double at_edge = outOfFrame(0.0, at_edge_events);
  const double braking = outOfFrame(testOptions().pipeline.recovery_deceleration, braking_events);
  EXPECT_GT(at_edge, 0.0) << "the stop should take the target out of frame without the margin";
  EXPECT_EQ(braking, 0.0) << "out of frame for " << braking << " s (" << at_edge
                          << " s without the braking margin)";
  EXPECT_GE(braking_events, 1);
}

TEST(ChaseFraming, RecoveryStartsAtTheImageEdgeAndAimsAtTheObservedMotion) {
  // Recovery starts while the observed aim point is still inside the image (within
  // recovery_margin of its edge), and the recovering replans after the swerve aim at the
  // target's motion as observed: their aim point one layer ahead is, on average, closer to the
  // true target than the forecast's.
  ChasePipeline p(world().esdf, world().esdf, {{15, 0, 0.3}}, testOptions());
  const CameraOptions& cam = p.options().camera;
  const double layer = p.options().prediction.horizon / p.options().preplanner.N;
  int early = 0, recovering = 0;
  double aim_error = 0, forecast_error = 0;
  runFramed(p, 14.0, swervingTarget, [&](Timestamp now, const StepReport& r) {
    const double t = secondsBetween(t0(), now);
    if (r.recovery_started) {
      const ChaserState s = p.reference(now);
      const double t_obs = 0.1 * std::floor(t / 0.1 + 1e-9);  // the last observation
      early += inFieldOfView(cam, toTPoint(s.position), s.yaw, cam.pitchOf(s.pitch),
                             swervingTarget(t_obs));
    }
    if (!r.recovering || !r.replanned || t <= kSwerve || r.aim_points.empty()) return;
    const Eigen::Vector3d truth = toEigen(swervingTarget(t + layer));
    ++recovering;
    aim_error += (toEigen(r.aim_points.front()) - truth).norm();
    forecast_error += (toEigen(p.prediction()->positionAt(addSeconds(now, layer))) - truth).norm();
  });
  EXPECT_GE(early, 1) << "no recovery started before the aim point left the image";
  ASSERT_GE(recovering, 1);
  EXPECT_LT(aim_error, forecast_error)
      << "over " << recovering << " recovering replans, mean error of their aim points "
      << aim_error / recovering << " m, of the forecast " << forecast_error / recovering << " m";
}

TEST(ChaseFraming, ConsecutiveReplansOnAnUnchangedSceneGiveNearlyTheSamePath) {
  // The target moves exactly as forecast; each adopted plan is compared with the one before
  // over their common time (largest distance). The lattice is world-anchored and the knots
  // move 0.2 s per replan, so a plan cannot stay exactly on the previous one: the median gap
  // must stay within 1.5 lattice steps (0.55 m here), and the consistency term must at least
  // halve the paper cost's gap (1.92 m here). Most of the footage gap is the zigzag that eq.
  // (6)'s integrals buy (a longer edge pays less): with the means of psi the plans keep within
  // half a lattice step of each other (0.11 m here).
  auto medianGap = [](PreplanOptions::CostVariant cost,
                      PreplanOptions::VisibilityTerm term =
                          PreplanOptions::VisibilityTerm::kIntegral) {
    ChaseOptions o = testOptions();
    o.preplanner.cost = cost;
    o.preplanner.visibility_term = term;
    o.preplanner.visibility_length = 0.34;
    ChasePipeline p(world().esdf, world().esdf, {{15, 0, 0.3}}, o);
    std::vector<double> gaps;
    std::optional<ReferencePlan> last;
    runFramed(p, 16.0, targetAt, [&](Timestamp now, const StepReport& r) {
      if (!r.adopted) return;
      if (last && secondsBetween(t0(), now) > 2.0) {
        double gap = 0;
        for (double s = 0; s <= last->duration() - secondsBetween(last->start(), now); s += kDt) {
          const Timestamp ts = addSeconds(now, s);
          gap = std::max(gap, (last->stateAt(ts).position - p.plan().stateAt(ts).position).norm());
        }
        gaps.push_back(gap);
      }
      last = p.plan();
    });
    EXPECT_GE(gaps.size(), 50u);
    std::sort(gaps.begin(), gaps.end());
    return gaps.empty() ? INFINITY : gaps[gaps.size() / 2];
  };
  const double footage = medianGap(PreplanOptions::CostVariant::kFootage);
  const double paper = medianGap(PreplanOptions::CostVariant::kPaper);
  EXPECT_LE(footage, 1.5 * testOptions().preplanner.resolution);
  EXPECT_LE(2 * footage, paper);
  const double mean =
      medianGap(PreplanOptions::CostVariant::kFootage, PreplanOptions::VisibilityTerm::kMean);
  EXPECT_LE(mean, 0.5 * testOptions().preplanner.resolution)
      << "the psi integrals' median gap is " << footage << " m";
}

// Target moving at 0.5 m/s at 20 deg to the lattice's x axis through the open part of the world.
mrpt::math::TPoint3D diagonalTarget(double t) {
  const double a = -20 * M_PI / 180;
  return {0.5 * t * std::cos(a), 0.5 * t * std::sin(a), 0.3};
}

TEST(ChaseFraming, ChaserFollowingATargetInTheOpenFliesNoFartherThanIt) {
  // On an open, unchanged scene the flight after the first seconds is barely longer than the
  // target's path. With eq. (6)'s psi integrals a longer edge pays less visibility cost, so the
  // cheapest step is cbrt(w_v / (2 psi)) per layer (0.8 m for psi = 1 m, the target makes 0.5 m):
  // the plans zigzag from node to node to make up the length (1.2x the target's path).
  auto flightRatio = [](PreplanOptions::VisibilityTerm term) {
    ChaseOptions o = testOptions();
    o.preplanner.visibility_term = term;
    o.preplanner.visibility_length = 0.34;
    ChasePipeline p(world().esdf, world().esdf, {diagonalTarget(30.0)}, o);
    constexpr double kFrom = 4.0, kTo = 16.0;  // [s]
    double flight = 0;
    std::optional<Eigen::Vector3d> last;
    runFramed(p, kTo, diagonalTarget, [&](Timestamp now, const StepReport&) {
      if (secondsBetween(t0(), now) < kFrom) return;
      const Eigen::Vector3d x = p.reference(now).position;
      if (last) flight += (x - *last).norm();
      last = x;
    });
    return flight / (toEigen(diagonalTarget(kTo)) - toEigen(diagonalTarget(kFrom))).norm();
  };
  const double integral = flightRatio(PreplanOptions::VisibilityTerm::kIntegral);
  const double mean = flightRatio(PreplanOptions::VisibilityTerm::kMean);
  EXPECT_GT(integral, 1.1) << "the zigzag of the psi integrals should show here";
  EXPECT_LE(mean, 1.05) << "the integrals fly " << integral << "x the target's path";
}

// Target walking at 0.5 m/s along +x to (4, 0), then turning sharply to -y, through the open.
mrpt::math::TPoint3D turningTarget(double t) {
  constexpr double kSpeed = 0.5, kCorner = 4.0;  // [m/s], [m]
  const double s = kSpeed * t;
  return s < kCorner ? mrpt::math::TPoint3D{s, 0.0, 0.3}
                     : mrpt::math::TPoint3D{kCorner, kCorner - s, 0.3};
}

// Target walking at 0.5 m/s along +x to (4, 0) and back along its own track.
mrpt::math::TPoint3D reversingTarget(double t) {
  constexpr double kSpeed = 0.5, kTurn = 4.0;  // [m/s], [m]
  const double s = kSpeed * t;
  return {s < kTurn ? s : 2 * kTurn - s, 0.0, 0.3};
}

/// Flight of the chaser over [2, 16] s against the target's path over the same time.
double turnFlightRatio(ChasePipeline& p,
                       const std::function<mrpt::math::TPoint3D(double)>& target) {
  constexpr double kFrom = 2.0, kTo = 16.0;  // [s]
  double flight = 0, path = 0;
  std::optional<Eigen::Vector3d> last, last_target;
  runFramed(p, kTo, target, [&](Timestamp now, const StepReport&) {
    const double t = secondsBetween(t0(), now);
    if (t < kFrom) return;
    const Eigen::Vector3d x = p.reference(now).position, y = toEigen(target(t));
    if (last) flight += (x - *last).norm(), path += (y - *last_target).norm();
    last = x, last_target = y;
  });
  return flight / path;
}

/// The same in the open world.
double turnFlightRatio(const ChaseOptions& o,
                       const std::function<mrpt::math::TPoint3D(double)>& target,
                       const std::vector<mrpt::math::TPoint3D>& via) {
  ChasePipeline p(world().esdf, world().esdf, via, o);
  return turnFlightRatio(p, target);
}

TEST(ChaseFraming, ChaserFliesNoFartherThanATargetTurningOrReversing) {
  // A target turning a right-angled corner, in the open and in a corridor too narrow to cut
  // inside the corner, and one walking back along its own track: the chaser flies no farther
  // than the target in any of them.
  // An L-shaped corridor 2.4 m wide between walls 4 m high: along +x for x < 5.2, |y| < 1.2,
  // then down -y for x in (2.8, 5.2).
  static const World corner(gridOf({-2, -8, -0.2}, 80, 100, 42, [](const mrpt::math::TPoint3D& c) {
    const bool along = c.x < 5.2 && std::abs(c.y) < 1.2;
    const bool down = c.x > 2.8 && c.x < 5.2 && c.y < 1.2;
    return c.z < 0 || !(along || down);
  }));
  const std::vector<mrpt::math::TPoint3D> corner_via = {{4, 0, 0.3}, {4, -5.5, 0.3}};
  ChaseOptions o = testOptions();
  o.preplanner.visibility_term = PreplanOptions::VisibilityTerm::kMean;
  o.preplanner.visibility_length = 0.34;
  ChasePipeline walled(corner.esdf, corner.esdf, corner_via, o);
  EXPECT_LE(turnFlightRatio(o, turningTarget, corner_via), 1.0) << "turn in the open";
  EXPECT_LE(turnFlightRatio(walled, turningTarget), 1.0) << "turn in the corridor";
  EXPECT_LE(turnFlightRatio(o, reversingTarget, {{4, 0, 0.3}, {-4, 0, 0.3}}), 1.0) << "reversal";
}

TEST(ChaseFraming, TravelTermGateSeesTheTurnTheTargetHasJustMade) {
  // The target turns a right angle at t = 8 s in the open. With the gate at 60 deg, the
  // forecast alone (turn_history = 0) opens it in fewer replans that charge the travel term
  // than the forecast with the observed past step; the chaser flies no farther than the
  // target in either case.
  const std::vector<mrpt::math::TPoint3D> via = {{4, 0, 0.3}, {4, -5.5, 0.3}};
  auto charged = [&](double history, double& ratio) {
    ChaseOptions o = testOptions();
    o.preplanner.visibility_term = PreplanOptions::VisibilityTerm::kMean;
    o.preplanner.visibility_length = 0.34;
    o.preplanner.w_travel = 4.0;
    o.preplanner.travel_turn = 60.0 * M_PI / 180;
    o.pipeline.turn_history = history;
    ChasePipeline p(world().esdf, world().esdf, via, o);
    int open = 0;
    runFramed(p, 16.0, turningTarget, [&](Timestamp, const StepReport& r) {
      if (r.preplan && r.preplan->usable() && r.preplan->terms.motion > 0) ++open;
    });
    ChasePipeline q(world().esdf, world().esdf, via, o);
    ratio = turnFlightRatio(q, turningTarget);
    return open;
  };
  double ratio_forecast = 0, ratio_history = 0;
  const int forecast = charged(0.0, ratio_forecast);
  const int history = charged(2.0, ratio_history);
  EXPECT_GT(history, forecast);
  EXPECT_LE(ratio_forecast, 1.0);
  EXPECT_LE(ratio_history, 1.0);
}

TEST(ChasePipeline, ForcedStageFailureFallsBackAndStaysClear) {
  ChaseOptions o = testOptions();
  o.pipeline.time_budget = 1e-9;  // every replan is "too slow"
  o.pipeline.enforce_time_budget = true;
  ChasePipeline p(world().esdf, world().esdf, {{15, 0, 0.3}}, o);
  const LoopStats s = runLoop(p, 5.0);
  EXPECT_GT(s.replans, 10);
  EXPECT_EQ(s.adopted, 0);
  EXPECT_EQ(s.fallbacks, s.replans);
  EXPECT_GT(s.min_clearance, 0.3);
  // Never adopted a plan: the chaser hovers where it started.
  EXPECT_NEAR((p.reference(addSeconds(t0(), 5.0)).position - startState().position).norm(), 0.0,
              1e-12);
}

TEST(ChasePipeline, FailureAfterGoodPlansKeepsThenBrakes) {
  ChasePipeline good(world().esdf, world().esdf, {{15, 0, 0.3}}, testOptions());
  runLoop(good, 6.0);
  ASSERT_EQ(good.plan().kind(), ReferencePlan::Kind::kSmooth);
  const Timestamp now = addSeconds(t0(), 6.0);
  const double period = testOptions().pipeline.replan_period;

  // 1. The next replan fails while the last plan is still clear: it is kept.
  good.setForcedReplanFailure(true);
  const Timestamp t_fail = addSeconds(now, period);
  good.addObservation({t_fail, targetAt(6.0 + period)});
  const ReferencePlan last = good.plan();
  const StepReport kept = good.step(t_fail);
  ASSERT_TRUE(kept.replanned);
  EXPECT_FALSE(kept.adopted);
  EXPECT_EQ(kept.status, ReplanStatus::kInjectedFault) << kept.message;
  EXPECT_EQ(kept.fallback, StepReport::Fallback::kKeepLastPlan) << kept.message;
  ASSERT_EQ(good.plan().kind(), ReferencePlan::Kind::kSmooth);
  EXPECT_EQ(good.plan().start(), last.start());  // the very same plan

  // 2. The map changes: a wall (0.4 m thick, across x) appears across the kept plan, where the
  // plan will be at 80 % of its remaining time; the plan is then no longer clear.
  OccupancyGrid changed = world().grid;
  const auto& g = changed.geometry();
  const auto x = good.reference(t_fail).position;
  const double remaining = good.plan().duration() - secondsBetween(good.plan().start(), t_fail);
  const double x_wall = good.reference(addSeconds(t_fail, 0.8 * remaining)).position.x();
  ASSERT_GT(x_wall - 0.2 - x.x(), 0.3) << "the kept plan must head +x, away from the wall";
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        if (c.x > x_wall - 0.2 && c.x < x_wall + 0.2)
          changed.setCell(i, j, k, OccupancyGrid::kOccupied);
      }
  const Esdf changed_esdf = Esdf::compute(changed);
  const Timestamp t_wall = addSeconds(t_fail, 0.01);
  ASSERT_LT(
      good.plan().minClearance(changed_esdf, t_wall, testOptions().pipeline.clearance_check_dt),
      testOptions().pipeline.plan_min_clearance);
  good.setCollisionField(changed_esdf);
  const ChaserState moving = good.reference(t_wall);
  ASSERT_GT(moving.velocity.norm(), 0.1);
  const StepReport braked = good.step(t_wall);
  EXPECT_FALSE(braked.replanned);  // no replan due: the kept plan is re-checked
  EXPECT_EQ(braked.status, ReplanStatus::kPlanLostClearance) << braked.message;
  EXPECT_EQ(braked.fallback, StepReport::Fallback::kBrake) << braked.message;

  // 3. The braking plan starts from the state then (C1) and decelerates monotonically to rest.
  const ReferencePlan& plan = good.plan();
  ASSERT_EQ(plan.kind(), ReferencePlan::Kind::kBrake);
  EXPECT_LT((plan.stateAt(t_wall).position - moving.position).norm(), kContinuity);
  EXPECT_LT((plan.stateAt(t_wall).velocity - moving.velocity).norm(), kContinuity);
  EXPECT_GT(plan.duration(), 0.0);
  double speed = moving.velocity.norm();
  for (double s = kDt; s <= plan.duration() + kDt; s += kDt) {
    const double v = plan.stateAt(addSeconds(t_wall, s)).velocity.norm();
    EXPECT_LE(v, speed + kContinuity) << "s = " << s;
    speed = v;
  }
  const ChaserState rest = plan.stateAt(addSeconds(t_wall, plan.duration() + 1.0));
  EXPECT_EQ(rest.velocity.norm(), 0.0);
  // The reference from now on stays clear of the new wall.
  EXPECT_GT(plan.minClearance(changed_esdf, t_wall, 0.02), 0.0);
}

// The open world of world() with a slot (occupied cell centres at |y| >= 0.15, phi = 0.2 m on
// its centre line, x in [-1.7, -0.5]), closed at x = -1.7 and open towards the target's route
// at +x, its walls 2.5 m high: inside, phi < r_safe.
struct SlotWorld {
  Esdf esdf;
  SlotWorld() {
    OccupancyGrid grid = world().grid;
    const auto& g = grid.geometry();
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const auto c = g.cellCenter(i, j, k);
          const bool sides = c.x > -1.9 && c.x < -0.5 && std::abs(c.y) > 0.1 && std::abs(c.y) < 0.4;
          const bool back = c.x > -1.9 && c.x < -1.7 && std::abs(c.y) < 0.4;
          if ((sides || back) && c.z < 2.5) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
        }
    esdf = Esdf::compute(grid);
  }
};

TEST(ChasePipeline, ChaserStartingInsideRSafeWhereNoStraightEscapeExistsGetsOut) {
  static const SlotWorld slot;
  const Esdf& esdf = slot.esdf;
  const ChaseOptions o = testOptions();
  const double r_safe = o.preplanner.r_safe;
  ChaserState start;
  start.position = Eigen::Vector3d(-0.9, 0.06, 1.5);  // 0.4 m inside the slot, near its +y wall
  auto phiAt = [&](const Eigen::Vector3d& x) { return esdf.distance(toTPoint(x)); };
  const double phi0 = phiAt(start.position);
  ASSERT_GT(phi0, 0.0);
  ASSERT_LT(phi0, r_safe);
  {
    // The premise: the straight line up the gradient gets closer to a wall before it reaches
    // r_safe (the slot's centre has phi = 0.25 m < r_safe).
    Eigen::Vector3d g;
    esdf.distanceAndGradient(toTPoint(start.position), &g);
    double best = phi0, worst = phi0;
    for (double s = 0; s <= 2.0 && best < r_safe; s += 0.01) {
      const double phi = phiAt(start.position + s * g.normalized());
      best = std::max(best, phi);
      worst = std::min(worst, phi);
    }
    ASSERT_TRUE(best < r_safe || worst < phi0 - 0.01)
        << "a straight escape exists: phi0 " << phi0 << ", best " << best << ", worst " << worst;
  }
  ChasePipeline p(esdf, esdf, {{7, 0, 0.3}, {15, 0, 0.3}}, o);
  p.reset(t0(), start);
  constexpr double kMaxEscape = 4.0;        // [s] the chaser is outside r_safe within this
  constexpr double kClearanceSlack = 0.01;  // [m] sampled reference against the exact path
  double t_safe = -1, min_phi_escaping = phi0, min_phi = phi0;
  int escapes = 0, adopted_after = 0;
  for (double t = 0; t <= 12.0 + 1e-9; t += kDt) {
    const Timestamp now = addSeconds(t0(), t);
    if (std::fmod(t + 1e-9, 0.1) < kDt) p.addObservation({now, targetAt(t)});
    const StepReport r = p.step(now);
    if (r.fallback == StepReport::Fallback::kEscape) {
      ++escapes;
      EXPECT_EQ(r.preplan->status, PreplanStatus::kHoldUnsafeStart) << r.message;
    }
    if (r.adopted && t_safe >= 0) ++adopted_after;
    const double phi = phiAt(p.reference(now).position);
    min_phi = std::min(min_phi, phi);
    if (t_safe < 0) min_phi_escaping = std::min(min_phi_escaping, phi);
    if (t_safe < 0 && phi >= r_safe) t_safe = t;
  }
  EXPECT_GE(escapes, 1);
  ASSERT_GE(t_safe, 0.0) << "the chaser never left r_safe";
  EXPECT_LT(t_safe, kMaxEscape);
  EXPECT_GE(min_phi_escaping, phi0 - kClearanceSlack) << "it went closer to a wall than it started";
  EXPECT_GT(min_phi, 0.0) << "collision";
  // It chased afterwards: plans adopted at the replan rate, and it ends within d_u + 0.5 m.
  EXPECT_GE(adopted_after, 30);
  const auto x = p.reference(addSeconds(t0(), 12.0)).position;
  const auto tp = targetAt(12.0);
  EXPECT_LT((Eigen::Vector3d(tp.x, tp.y, tp.z) - x).norm(), o.preplanner.d_u + 0.5);
}

TEST(ChasePipeline, MapChangeUnderThePlanReplansAtOnceElseNot) {
  ChasePipeline p(world().esdf, world().esdf, {{15, 0, 0.3}}, testOptions());
  runLoop(p, 6.0);
  ASSERT_EQ(p.plan().kind(), ReferencePlan::Kind::kSmooth);
  const Timestamp now = addSeconds(t0(), 6.0 + 0.5 * kDt);  // between two steps of runLoop
  const double dt = testOptions().pipeline.clearance_check_dt;
  // An obstacle far from the plan: nothing to do.
  OccupancyGrid far = world().grid;
  const auto& g = far.geometry();
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) far.setCell(i, g.ny - 1 - j, k, OccupancyGrid::kOccupied);
  const Esdf far_esdf = Esdf::compute(far);
  ASSERT_GE(p.plan().minClearance(far_esdf, now, dt), testOptions().preplanner.r_safe);
  EXPECT_FALSE(p.mapChanged(now, far_esdf, world().esdf));
  // A 0.6 m cube where the plan will be 1 s from now: its clearance falls below r_safe, and the
  // next step replans (before its period is due) on the new field.
  OccupancyGrid near = world().grid;
  const Eigen::Vector3d c = p.reference(addSeconds(now, 1.0)).position;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto q = g.cellCenter(i, j, k);
        if (std::abs(q.x - c.x()) < 0.3 && std::abs(q.y - c.y()) < 0.3 &&
            std::abs(q.z - c.z()) < 0.3)
          near.setCell(i, j, k, OccupancyGrid::kOccupied);
      }
  const Esdf near_esdf = Esdf::compute(near);
  ASSERT_LT(p.plan().minClearance(near_esdf, now, dt), testOptions().preplanner.r_safe);
  EXPECT_TRUE(p.mapChanged(now, near_esdf, world().esdf));
  // The same loop without the change does not replan at that step (not due).
  ChasePipeline same(world().esdf, world().esdf, {{15, 0, 0.3}}, testOptions());
  runLoop(same, 6.0);
  EXPECT_FALSE(same.step(addSeconds(now, 0.01)).replanned);
  const StepReport rep = p.step(addSeconds(now, 0.01));
  EXPECT_TRUE(rep.replanned) << rep.message;
  if (rep.adopted) {
    EXPECT_GT(p.plan().minClearance(near_esdf, addSeconds(now, 0.01), dt), 0.0);
  } else {
    EXPECT_NE(rep.fallback, StepReport::Fallback::kNone) << rep.message;
  }
  EXPECT_THROW(p.mapChanged(now, Esdf{}, world().esdf), std::invalid_argument);
}

TEST(ReferencePlan, BrakeIsC1AndStops) {
  ChaserState s;
  s.position = Eigen::Vector3d(1, 2, 3);
  s.velocity = Eigen::Vector3d(1.0, -0.5, 0.2);
  const auto plan = ReferencePlan::brake(t0(), s, 2.0);
  EXPECT_NEAR((plan.stateAt(t0()).position - s.position).norm(), 0, 1e-12);
  EXPECT_NEAR((plan.stateAt(t0()).velocity - s.velocity).norm(), 0, 1e-12);
  const double T = s.velocity.norm() / 2.0;
  EXPECT_NEAR(plan.duration(), T, 1e-12);
  const auto end = plan.stateAt(addSeconds(t0(), T + 1));
  EXPECT_EQ(end.velocity.norm(), 0.0);
  const double stop_dist = s.velocity.squaredNorm() / (2 * 2.0);
  EXPECT_NEAR((end.position - s.position).norm(), stop_dist, 1e-9);
}

}  // namespace
}  // namespace cinechaser
