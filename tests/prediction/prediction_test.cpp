// Behaviour of predictTarget (paper §III) on synthetic worlds.
#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/prediction/Prediction.h>
#include <cinechaser/prediction/PredictionCost.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TestWorld.h"

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;
using test::Box;

constexpr double kTol = 1e-6;       // [m] exact-arithmetic agreement (converged solves)
constexpr double kAgreeTol = 1e-3;  // [m] Ceres vs covariant optimum
constexpr double kGradTol = 1e-5;   // [m] norm of the eq. (1) gradient at a converged optimum
constexpr double kUnevenTol =
    5e-3;  // [m] along-track error when g is not a whole number of steps away
// [m] how far inside the CHOMP band a converged point may sit: at the optimum 1/rho (eps - phi)/eps
// balances the smoothness pull (a few mm here), since the hinge's slope vanishes at phi = eps.
constexpr double kMarginTol = 1e-2;

const Timestamp kT0 = timestampFromSeconds(1000.0);

Esdf emptyWorld() { return test::makeWorld({0, 0, 0}, {20, 10, 2}, 0.1, {}); }

PredictionInput lineInput(const Esdf& esdf, const TPoint3D& start, const TPoint3D& v,
                          double duration, std::vector<TPoint3D> via, double dt_pred) {
  PredictionInput in;
  in.observations =
      test::lineObservations(kT0, start, v, static_cast<int>(std::lround(duration / 0.1)) + 1, 0.1);
  in.via_points = std::move(via);
  in.esdf = &esdf;
  in.t = addSeconds(in.observations.back().stamp, dt_pred);
  return in;
}

double minPhiAlong(const Esdf& esdf, const std::vector<TPoint3D>& path, std::size_t from) {
  double m = std::numeric_limits<double>::infinity();
  for (std::size_t k = from; k + 1 < path.size(); ++k)
    for (int s = 0; s <= 50; ++s)
      m = std::min(m, esdf.distance(path[k] + (path[k + 1] - path[k]) * (s / 50.0)));
  return m;
}

TEST(Prediction, StraightLineContinuesAtObservedSpeed) {
  const Esdf esdf = emptyWorld();
  const TPoint3D start{1, 5, 1}, v{0.5, 0, 0};
  // 3 s of observations at 10 Hz; g on the line, a whole number of observed steps (0.25 m) ahead.
  const PredictionInput in = lineInput(esdf, start, v, 3.0, {{7, 5, 1}}, 0.2);
  const PredictionOptions opt;
  const PredictionResult r = predictTarget(in, opt);
  ASSERT_EQ(r.status, PredictionStatus::kOk) << r.message;
  EXPECT_NEAR(r.mean_speed, 0.5, kTol);
  for (int i = 0; i <= 40; ++i) {
    const double tau = 0.1 * i;
    const TPoint3D expected = start + v * (3.0 + 0.2 + tau);
    EXPECT_NEAR((r.trajectory.position(tau) - expected).norm(), 0.0, kTol) << "tau=" << tau;
  }
  EXPECT_DOUBLE_EQ(r.trajectory.startTime(), 0.0);
  EXPECT_DOUBLE_EQ(r.trajectory.endTime(), opt.horizon);
}

TEST(Prediction, StraightLineWithUnevenSpacingStaysOnTheLine) {
  const Esdf esdf = emptyWorld();
  const TPoint3D start{1, 5, 1}, v{0.5, 0, 0};
  const PredictionInput in = lineInput(esdf, start, v, 3.0, {{6.9, 5, 1}}, 0.2);
  const PredictionResult r = predictTarget(in, PredictionOptions{});
  ASSERT_EQ(r.status, PredictionStatus::kOk) << r.message;
  for (int i = 0; i <= 40; ++i) {
    const double tau = 0.1 * i;
    const TPoint3D p = r.trajectory.position(tau);
    EXPECT_NEAR(p.y, 5.0, kTol);
    EXPECT_NEAR(p.z, 1.0, kTol);
    EXPECT_NEAR(p.x, start.x + v.x * (3.2 + tau), kUnevenTol) << "tau=" << tau;
  }
}

// A 1 m x 2 m pillar, floor to ceiling, whose centre is 0.6 m to the left of the target's line
// y = 4: the straight line to g crosses it, and the field pushes the path to the right.
Esdf pillarWorld() {
  return test::makeWorld({0, 0, 0}, {12, 8, 2}, 0.1, {Box{{5, 3.6, -1}, {6, 5.6, 3}}});
}

PredictionInput pillarInput(const Esdf& esdf) {
  return lineInput(esdf, {0.5, 4, 1}, {0.5, 0, 0}, 3.0, {{10, 4, 1}}, 0.0);
}

TEST(Prediction, ObstacleBendsThePrediction) {
  const Esdf esdf = pillarWorld();
  const PredictionInput in = pillarInput(esdf);
  ASSERT_LT(minPhiAlong(esdf, {in.observations.back().position, in.via_points[0]}, 0), 0.0)
      << "the straight line to g must cross the pillar";
  for (const PredictionSolver solver : {PredictionSolver::kCeres, PredictionSolver::kCovariant}) {
    SCOPED_TRACE(toString(solver));
    PredictionOptions opt;
    opt.planar = true;
    opt.solver = solver;
    const PredictionResult r = predictTarget(in, opt);
    ASSERT_TRUE(r.status == PredictionStatus::kOk || r.status == PredictionStatus::kNotConverged)
        << r.message;
    EXPECT_LT(r.cost.total(), r.initial_cost.total());
    int beside = 0;
    for (const auto& z : r.path) {
      EXPECT_GE(esdf.distance(z), opt.obstacle_epsilon - kMarginTol) << z.asString();
      if (z.x >= 5 && z.x <= 6) {  // passes the pillar on its right
        EXPECT_LT(z.y, 3.6);
        ++beside;
      }
    }
    EXPECT_GE(beside, 1);
    EXPECT_GE(r.min_clearance, opt.obstacle_epsilon - kMarginTol);
    EXPECT_GT(minPhiAlong(esdf, r.path, 0), 0.0) << "a segment of the path crosses the pillar";
    for (int i = 0; i <= 40; ++i) EXPECT_GT(esdf.distance(r.trajectory.position(0.1 * i)), 0.0);
  }
}

TEST(Prediction, CeresAndCovariantAgreeOnTheOptimum) {
  // A pillar whose face is 0.3 m from the line: inside the CHOMP band, so the path bows away.
  const Esdf esdf = test::makeWorld({0, 0, 0}, {12, 8, 2}, 0.1, {Box{{5, 4.3, -1}, {6, 5.3, 3}}});
  const PredictionInput in = pillarInput(esdf);
  PredictionOptions ceres_opt;
  ceres_opt.planar = true;
  ceres_opt.function_tolerance = 1e-14;
  ceres_opt.max_iterations = 500;
  PredictionOptions cov_opt = ceres_opt;
  cov_opt.solver = PredictionSolver::kCovariant;
  cov_opt.covariant_step = 0.05;
  cov_opt.covariant_max_iterations = 20000;
  cov_opt.covariant_tolerance = 1e-9;
  cov_opt.max_solve_time = 5.0;
  const PredictionResult a = predictTarget(in, ceres_opt);
  const PredictionResult b = predictTarget(in, cov_opt);
  ASSERT_EQ(a.path.size(), b.path.size());
  EXPECT_GT(a.initial_cost.obstacle, 0.0) << "the scene must involve the obstacle term";
  double worst = 0;
  for (std::size_t k = 0; k < a.path.size(); ++k)
    worst = std::max(worst, (a.path[k] - b.path[k]).norm());
  EXPECT_LT(worst, kAgreeTol);
  EXPECT_LE(a.cost.total(), b.cost.total() + kTol);
  EXPECT_NEAR(a.cost.total(), b.cost.total(), kAgreeTol * kAgreeTol);
}

// Gradient of eq. (1) with respect to path point k, with the given observation weights.
Eigen::Vector3d eq1Gradient(const PredictionResult& r, const std::vector<double>& weights,
                            std::size_t k, const Esdf& esdf, const PredictionOptions& opt) {
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  if (k < r.num_observation_points)
    g += weights[k] * (toEigen(r.path[k]) - toEigen(r.observations_used[k].position));
  const double coef[3] = {1, -2, 1};
  for (int o = 0; o < 3; ++o) {
    if (k < static_cast<std::size_t>(o) || k - o + 2 >= r.path.size()) continue;
    const std::size_t j = k - o;
    g += coef[o] * (toEigen(r.path[j]) - 2 * toEigen(r.path[j + 1]) + toEigen(r.path[j + 2]));
  }
  Eigen::Vector3d grad_phi;
  const double phi = esdf.distanceAndGradient(r.path[k], &grad_phi);
  g += chompCostDerivative(phi, opt.obstacle_epsilon) / opt.rho * grad_phi;
  return g;
}

TEST(Prediction, RecencyWeightsAreExpGammaN) {
  // Noisy observations beside a pillar (inside the CHOMP band), so that Ceres has work to do.
  const Esdf esdf = test::makeWorld({0, 0, 0}, {12, 8, 2}, 0.1, {Box{{5, 4.3, -1}, {6, 5.3, 3}}});
  PredictionInput in = lineInput(esdf, {0.5, 4, 1}, {0.5, 0.02, 0}, 5.0, {{10, 4, 1}}, 0.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& o : in.observations) o.position += TPoint3D(noise(rng), noise(rng), noise(rng));
  PredictionOptions opt;
  opt.gamma = 0.3;
  opt.num_observations = 6;
  opt.num_path_points = 9;
  opt.function_tolerance = 1e-14;
  opt.max_iterations = 200;
  const PredictionResult r = predictTarget(in, opt);
  ASSERT_EQ(r.status, PredictionStatus::kOk) << r.message;
  ASSERT_GT(r.iterations, 0);
  ASSERT_EQ(r.observation_weights.size(), 6u);
  for (std::size_t n = 1; n <= 6; ++n)
    EXPECT_DOUBLE_EQ(r.observation_weights[n - 1], std::exp(0.3 * n));
  // The solver optimised with exactly these weights: eq. (1)'s gradient vanishes with them,
  // and not with the unit weights the authors' integer division produced.
  const std::vector<double> unit(6, 1.0);
  double with_exp = 0, with_unit = 0;
  for (std::size_t k = 0; k + 1 < r.path.size(); ++k) {
    with_exp = std::max(with_exp, eq1Gradient(r, r.observation_weights, k, esdf, opt).norm());
    with_unit = std::max(with_unit, eq1Gradient(r, unit, k, esdf, opt).norm());
  }
  EXPECT_LT(with_exp, kGradTol);
  EXPECT_GT(with_unit, 1e3 * kGradTol);
  // And the reported observation term is 1/2 sum exp(gamma n) |z_n - x_n|^2.
  double obs_cost = 0;
  for (std::size_t n = 0; n < 6; ++n)
    obs_cost +=
        0.5 * std::exp(0.3 * (n + 1)) * (r.path[n] - r.observations_used[n].position).sqrNorm();
  EXPECT_NEAR(r.cost.observation, obs_cost, kTol);
}

TEST(Prediction, TimeKnotsFollowEq7) {
  const Esdf esdf = pillarWorld();
  PredictionInput in;
  in.esdf = &esdf;
  in.via_points = {{10, 4, 1}};
  for (int i = 0; i <= 40; ++i) {  // accelerating target, 10 Hz
    const double t = 0.1 * i;
    in.observations.push_back({addSeconds(kT0, t), {0.5 + 0.2 * t + 0.05 * t * t, 4.0, 1.0}});
  }
  in.t = addSeconds(in.observations.back().stamp, 0.35);
  PredictionOptions opt;
  opt.planar = true;
  opt.observation_spacing = 1.0;
  const PredictionResult r = predictTarget(in, opt);
  ASSERT_FALSE(r.isHold()) << r.message;
  // Sampled 1 s apart, ending with the latest.
  ASSERT_EQ(r.observations_used.size(), 4u);
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR(secondsBetween(r.observations_used[k].stamp, in.observations.back().stamp), 3.0 - k,
                kTol);
  double travelled = 0;
  for (int k = 1; k < 4; ++k)
    travelled += (r.observations_used[k].position - r.observations_used[k - 1].position).norm();
  const double v_avg = travelled / 3.0;
  EXPECT_NEAR(r.mean_speed, v_avg, kTol);
  ASSERT_EQ(r.knot_times.size(), r.path.size());
  for (std::size_t k = 0; k < r.path.size(); ++k) {
    if (k < 4) {
      EXPECT_NEAR(r.knot_times[k], secondsBetween(in.t, r.observations_used[k].stamp), kTol);
    } else {
      EXPECT_NEAR(r.knot_times[k], r.knot_times[k - 1] + (r.path[k] - r.path[k - 1]).norm() / v_avg,
                  kTol);
    }
    if (r.knot_times[k] > 0 && r.knot_times[k] < opt.horizon) {  // eq. 8 passes through the knots
      EXPECT_NEAR((r.trajectory.position(r.knot_times[k]) - r.path[k]).norm(), 0.0, kTol);
    }
  }
}

TEST(Prediction, ViaPointAdvancesWhenTheTargetComesWithinDelta) {
  const Esdf esdf = emptyWorld();
  const TPoint3D start{1, 5, 1}, v{0.5, 0, 0};
  PredictionOptions opt;
  {  // passes 0.3 m from g_0 at x = 2.5: g becomes g_1
    const PredictionInput in =
        lineInput(esdf, start, v, 4.0, {{2.5, 5.3, 1}, {8, 5, 1}, {12, 5, 1}}, 0.0);
    const PredictionResult r = predictTarget(in, opt);
    EXPECT_EQ(r.via_point_index, 1u);
    EXPECT_EQ(r.via_points_advanced, 1u);
    ASSERT_FALSE(r.fixed_points.empty());
    EXPECT_NEAR((r.path[r.fixed_points[0]] - in.via_points[1]).norm(), 0.0, kTol);
  }
  {  // passes 0.6 m from g_0: g stays
    const PredictionInput in = lineInput(esdf, start, v, 4.0, {{2.5, 5.6, 1}, {8, 5, 1}}, 0.0);
    const PredictionResult r = predictTarget(in, opt);
    EXPECT_EQ(r.via_point_index, 0u);
    EXPECT_EQ(r.via_points_advanced, 0u);
    ASSERT_FALSE(r.fixed_points.empty());
    EXPECT_NEAR((r.path[r.fixed_points[0]] - in.via_points[0]).norm(), 0.0, kTol);
  }
  {  // two via-points passed in one call
    const PredictionInput in =
        lineInput(esdf, start, v, 4.0, {{2.5, 5.2, 1}, {2.6, 4.9, 1}, {9, 5, 1}}, 0.0);
    const PredictionResult r = predictTarget(in, opt);
    EXPECT_EQ(r.via_point_index, 2u);
    EXPECT_EQ(r.via_points_advanced, 2u);
  }
  {  // a loop: the final via-point is where the target started, outside the sampled window
    PredictionInput in = lineInput(esdf, start, v, 6.0, {{8, 5, 1}, {1, 5, 1}}, 0.0);
    in.via_point_index = 1;
    const PredictionResult r = predictTarget(in, opt);
    EXPECT_EQ(r.via_point_index, 1u);
    EXPECT_NE(r.status, PredictionStatus::kFinalViaPointReached) << r.message;
  }
}

TEST(Prediction, ContinuesThroughTheNextViaPointThenHolds) {
  const Esdf esdf = emptyWorld();
  // 0.5 m/s; g_0 is 1 m ahead, g_1 0.5 m to the side: both reached within H = 4 s (2 m).
  const PredictionInput in =
      lineInput(esdf, {1, 5, 1}, {0.5, 0, 0}, 3.0, {{3.5, 5, 1}, {3.5, 5.5, 1}}, 0.0);
  const PredictionOptions opt;
  const PredictionResult r = predictTarget(in, opt);
  ASSERT_EQ(r.status, PredictionStatus::kOk) << r.message;
  EXPECT_EQ(r.via_points_used, 2u);
  ASSERT_EQ(r.fixed_points.size(), 2u);
  EXPECT_EQ(r.fixed_points.back(), r.path.size() - 1);
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_NEAR((r.path[r.fixed_points[j]] - in.via_points[j]).norm(), 0.0, kTol);
    const double tj = r.knot_times[r.fixed_points[j]];
    ASSERT_LT(tj, opt.horizon);
    EXPECT_NEAR((r.trajectory.position(tj) - in.via_points[j]).norm(), 0.0, kTol);
  }
  EXPECT_NEAR((r.trajectory.position(opt.horizon) - in.via_points[1]).norm(), 0.0, kTol);
  // A far g: only g is on the path.
  const PredictionInput far =
      lineInput(esdf, {1, 5, 1}, {0.5, 0, 0}, 3.0, {{12, 5, 1}, {12, 9, 1}}, 0.0);
  EXPECT_EQ(predictTarget(far, opt).via_points_used, 1u);
}

TEST(Prediction, PlanarKeepsTheTargetHeight) {
  const Esdf esdf = emptyWorld();
  PredictionInput in = lineInput(esdf, {1, 5, 0.3}, {0.5, 0.2, 0}, 3.0, {{8, 7, 0.0}}, 0.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (auto& o : in.observations) o.position.z += noise(rng);
  PredictionOptions opt;
  opt.planar = true;
  const PredictionResult r = predictTarget(in, opt);
  ASSERT_EQ(r.status, PredictionStatus::kOk) << r.message;
  double sw = 0, swz = 0;
  for (std::size_t n = 0; n < r.observations_used.size(); ++n) {
    sw += r.observation_weights[n];
    swz += r.observation_weights[n] * r.observations_used[n].position.z;
  }
  EXPECT_NEAR(r.planar_height, swz / sw, kTol);
  for (const auto& z : r.path) EXPECT_NEAR(z.z, r.planar_height, kTol);
  for (const auto& p : r.trajectory.points()) EXPECT_NEAR(p.z, r.planar_height, kTol);
}

TEST(Prediction, ViaPointRuleIsPlanarForGroundTargetsAnd3dOtherwise) {
  PredictionOptions opt;
  opt.via_point_radius = 0.5;
  const mrpt::math::TPoint3D g{2.0, 0.0, 1.0};
  const mrpt::math::TPoint3D below{2.3, 0.0, 0.0};  // 0.3 m away horizontally, 1 m below
  opt.planar = false;
  EXPECT_FALSE(viaPointReached(below, g, opt));
  opt.planar = true;
  EXPECT_TRUE(viaPointReached(below, g, opt));
  EXPECT_FALSE(viaPointReached(below, {std::nan(""), 0.0, 1.0}, opt));
  // advanceViaPoints passes every via-point reached, in order, and stops at the first one not.
  const std::vector<mrpt::math::TPoint3D> via{{2.0, 0.0, 1.0}, {2.4, 0.0, 0.0}, {5.0, 0.0, 0.0}};
  EXPECT_EQ(advanceViaPoints(below, via, 0, opt), 2u);
  EXPECT_EQ(advanceViaPoints(below, via, 2, opt), 2u);
  opt.planar = false;
  EXPECT_EQ(advanceViaPoints(below, via, 0, opt), 0u);
}

}  // namespace
}  // namespace cinechaser
