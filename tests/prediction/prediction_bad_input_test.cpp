// Every kind of bad input gets a defined status and a defined, finite result.
#include <cinechaser/prediction/Prediction.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "ErrorMessages.h"
#include "TestWorld.h"

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;

constexpr double kTol = 1e-9;  // [m]
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

const Timestamp kT0 = timestampFromSeconds(500.0);

class BadInput : public ::testing::Test {
 protected:
  // 10 x 10 x 2 m, a 1 m cube-column at x, y in [6, 7].
  Esdf esdf_ = test::makeWorld({0, 0, 0}, {10, 10, 2}, 0.1, {test::Box{{6, 6, -1}, {7, 7, 3}}});
  PredictionOptions opt_;

  PredictionInput moving(std::vector<TPoint3D> via = {{8, 2, 1}}) const {
    PredictionInput in;
    in.observations = test::lineObservations(kT0, {1, 2, 1}, {0.5, 0, 0}, 31, 0.1);
    in.via_points = std::move(via);
    in.esdf = &esdf_;
    in.t = in.observations.back().stamp;
    return in;
  }
};

// No NaN or Inf anywhere in the result.
void expectFinite(const PredictionResult& r) {
  for (const auto& p : r.path) EXPECT_TRUE(isFinite(p)) << p.asString();
  for (double t : r.knot_times) EXPECT_TRUE(std::isfinite(t));
  for (const auto& p : r.trajectory.points()) EXPECT_TRUE(isFinite(p)) << p.asString();
  for (double t : r.trajectory.times()) EXPECT_TRUE(std::isfinite(t));
  EXPECT_TRUE(std::isfinite(r.cost.total()));
  EXPECT_TRUE(std::isfinite(r.mean_speed));
}

void expectHoldAt(const PredictionResult& r, const TPoint3D& p, double horizon) {
  EXPECT_TRUE(r.isHold()) << toString(r.status);
  EXPECT_TRUE(r.usable());
  ASSERT_FALSE(r.trajectory.empty());
  EXPECT_DOUBLE_EQ(r.trajectory.endTime(), horizon);
  for (double tau : {0.0, 1.0, horizon})
    EXPECT_NEAR((r.trajectory.position(tau) - p).norm(), 0.0, kTol);
}

// A motion forecast (not a hold): it moves forward along +x.
void expectMovingForecast(const PredictionResult& r, double horizon) {
  ASSERT_TRUE(r.usable());
  EXPECT_FALSE(r.isHold()) << toString(r.status);
  EXPECT_GT(r.trajectory.position(horizon).x, r.trajectory.position(0).x + 0.5);
}

TEST_F(BadInput, NoObservationGivesAnEmptyForecast) {
  PredictionInput in = moving();
  in.observations.clear();
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_EQ(r.status, PredictionStatus::kTooFewObservations);
  EXPECT_TRUE(r.trajectory.empty());
  EXPECT_FALSE(r.usable());
  EXPECT_FALSE(r.message.empty());
}

TEST_F(BadInput, OneObservationHolds) {
  PredictionInput in = moving();
  in.observations.resize(1);
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_EQ(r.status, PredictionStatus::kTooFewObservations);
  expectHoldAt(r, in.observations[0].position, opt_.horizon);
  expectFinite(r);
}

TEST_F(BadInput, EqualTimestampsHoldAtTheLastGiven) {
  PredictionInput in = moving();
  for (auto& o : in.observations) o.stamp = kT0;
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_EQ(r.status, PredictionStatus::kEqualTimestamps);
  expectHoldAt(r, in.observations.back().position, opt_.horizon);
  expectFinite(r);
}

TEST_F(BadInput, SomeRepeatedTimestampsAreMerged) {
  PredictionInput in = moving();
  in.observations.insert(in.observations.begin() + 10, in.observations[10]);
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_EQ(r.status, PredictionStatus::kOk) << r.message;
  expectMovingForecast(r, opt_.horizon);
}

TEST_F(BadInput, StationaryTargetHolds) {
  PredictionInput in = moving();
  for (auto& o : in.observations) o.position = {3, 3, 1};
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_EQ(r.status, PredictionStatus::kStationaryTarget);
  expectHoldAt(r, {3, 3, 1}, opt_.horizon);
  expectFinite(r);
}

TEST_F(BadInput, NaNAndInfObservationsAreDropped) {
  PredictionInput in = moving();
  in.observations[30].position.x = kNaN;  // the latest
  in.observations[20].position.y = kInf;
  in.observations[10].position.z = -kInf;
  const PredictionResult r = predictTarget(in, opt_);
  // Dropping them is a warning: the outcome is that of the forecast from the rest.
  EXPECT_EQ(r.status, PredictionStatus::kOk) << r.message;
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0].code, PredictionWarningCode::kDroppedObservations);
  EXPECT_NE(r.warnings[0].message.find("dropped 3"), std::string::npos) << r.warnings[0].message;
  EXPECT_EQ(r.observations_used.back().stamp, in.observations[29].stamp);
  expectMovingForecast(r, opt_.horizon);
  expectFinite(r);
}

TEST_F(BadInput, AllObservationsNaNGiveNoForecast) {
  PredictionInput in = moving();
  for (auto& o : in.observations) o.position.x = kNaN;
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_EQ(r.status, PredictionStatus::kTooFewObservations);
  EXPECT_TRUE(r.trajectory.empty());
  EXPECT_TRUE(r.hasWarning(PredictionWarningCode::kDroppedObservations));
}

TEST_F(BadInput, NaNViaPointExtrapolates) {
  const PredictionResult r = predictTarget(moving({{kNaN, 2, 1}}), opt_);
  EXPECT_EQ(r.status, PredictionStatus::kInvalidViaPoint);
  EXPECT_TRUE(r.fixed_points.empty());
  expectMovingForecast(r, opt_.horizon);
  expectFinite(r);
  // Extrapolation continues the observed line at the observed speed (no obstacle near).
  EXPECT_NEAR(r.trajectory.position(opt_.horizon).x, 1 + 0.5 * (3 + opt_.horizon), 1e-3);
}

TEST_F(BadInput, ViaPointOutsideTheMapExtrapolates) {
  const PredictionResult r = predictTarget(moving({{15, 2, 1}}), opt_);
  EXPECT_EQ(r.status, PredictionStatus::kViaPointOutsideMap);
  EXPECT_TRUE(r.fixed_points.empty());
  expectMovingForecast(r, opt_.horizon);
  expectFinite(r);
}

TEST_F(BadInput, ViaPointInsideAnObstacleIsMovedOut) {
  PredictionInput in = moving({{6.5, 6.5, 1}});
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_EQ(r.status, PredictionStatus::kOk) << r.message;
  EXPECT_TRUE(r.hasWarning(PredictionWarningCode::kViaPointMoved));
  ASSERT_EQ(r.fixed_points.size(), 1u);
  const TPoint3D g = r.path[r.fixed_points[0]];
  EXPECT_GE(esdf_.distance(g), opt_.obstacle_epsilon);
  EXPECT_LT((g - in.via_points[0]).norm(), 1.5);  // the nearest way out of the 1 m column
  expectFinite(r);
}

TEST_F(BadInput, ObservationInsideAnObstacleStillForecasts) {
  PredictionInput in = moving();
  in.observations =
      test::lineObservations(kT0, {4.7, 6.5, 1}, {0.5, 0, 0}, 31, 0.1);  // ends in the column
  in.t = in.observations.back().stamp;
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_TRUE(r.hasWarning(PredictionWarningCode::kObservationInObstacle)) << r.message;
  EXPECT_NE(r.status, PredictionStatus::kViaPointInObstacle);
  ASSERT_TRUE(r.usable());
  expectFinite(r);
}

TEST_F(BadInput, AllViaPointsPassedHolds) {
  PredictionInput in = moving();
  in.via_point_index = 1;
  const PredictionResult r = predictTarget(in, opt_);
  EXPECT_EQ(r.status, PredictionStatus::kFinalViaPointReached);
  expectHoldAt(r, in.observations.back().position, opt_.horizon);
}

TEST_F(BadInput, NoViaPointsExtrapolates) {
  const PredictionResult r = predictTarget(moving({}), opt_);
  EXPECT_EQ(r.status, PredictionStatus::kNoViaPoints);
  expectMovingForecast(r, opt_.horizon);
  expectFinite(r);
}

TEST_F(BadInput, TimeLimitStopsTheSolver) {
  PredictionOptions opt = opt_;
  opt.solver = PredictionSolver::kCovariant;
  opt.covariant_max_iterations = 100000;  // the largest cap allowed
  opt.covariant_tolerance = 1e-300;
  opt.max_solve_time = 0.01;
  const PredictionResult r = predictTarget(moving({{9, 6.5, 1}}), opt);
  EXPECT_LT(r.solve_ms, 1e3 * (0.01 + 0.05));
  expectFinite(r);
}

TEST_F(BadInput, RandomInputsNeverThrowOrProduceNaN) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> coord(-5.0, 15.0), dt(0.0, 0.6);
  std::uniform_int_distribution<int> count(0, 12), pick(0, 9);
  for (int trial = 0; trial < 200; ++trial) {
    PredictionInput in;
    in.esdf = &esdf_;
    double t = 0;
    for (int i = count(rng); i > 0; --i) {
      t += pick(rng) == 0 ? 0.0 : dt(rng);  // some repeated timestamps
      TPoint3D p(coord(rng), coord(rng), 0.2 * coord(rng));
      if (pick(rng) == 0) p.y = kNaN;
      in.observations.push_back({addSeconds(kT0, t), p});
    }
    for (int i = pick(rng) / 3; i > 0; --i)
      in.via_points.push_back({coord(rng), coord(rng), 0.2 * coord(rng)});
    in.via_point_index = in.via_points.empty()
                             ? 0
                             : static_cast<std::size_t>(pick(rng)) % (in.via_points.size() + 1);
    in.t = addSeconds(kT0, t + dt(rng));
    PredictionOptions opt = opt_;
    opt.planar = trial % 2 == 0;
    opt.solver = trial % 3 == 0 ? PredictionSolver::kCovariant : PredictionSolver::kCeres;
    PredictionResult r;
    ASSERT_NO_THROW(r = predictTarget(in, opt)) << "trial " << trial;
    expectFinite(r);
    EXPECT_LE(r.via_point_index, in.via_points.size());
  }
}

TEST_F(BadInput, BrokenPreconditionsThrow) {
  PredictionInput in = moving();
  in.esdf = nullptr;
  EXPECT_THROW(predictTarget(in, opt_), std::invalid_argument);
  in = moving();
  in.via_point_index = 2;
  EXPECT_THROW(predictTarget(in, opt_), std::invalid_argument);
  // Invalid options are a configuration error, named as in the INI file.
  PredictionOptions bad = opt_;
  bad.rho = 0;
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { predictTarget(moving(), bad); },
                                                  {"[prediction] rho = 0"}));
}

}  // namespace
}  // namespace cinechaser
