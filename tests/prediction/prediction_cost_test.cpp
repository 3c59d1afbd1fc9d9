// The obstacle term of eq. (1): CHOMP's hinge and the Ceres residual on the templated ESDF.
#include <ceres/ceres.h>
#include <cinechaser/prediction/PredictionCost.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "TestWorld.h"

namespace cinechaser {
namespace {

constexpr double kTol = 1e-12;       // exact formulas
constexpr double kFdStep = 1e-6;     // [m] central finite-difference step
constexpr double kFdTol = 1e-6;      // absolute error allowed on a Jacobian entry
constexpr double kKinkGuard = 1e-4;  // stay this far (in cells, or metres of phi) from kinks

TEST(ChompCost, MatchesRatliffsHinge) {
  const double eps = 0.5;
  EXPECT_NEAR(chompCost(-0.3, eps), 0.3 + eps / 2, kTol);
  EXPECT_NEAR(chompCost(0.0, eps), eps / 2, kTol);
  EXPECT_NEAR(chompCost(0.2, eps), (0.2 - eps) * (0.2 - eps) / (2 * eps), kTol);
  EXPECT_EQ(chompCost(eps, eps), 0.0);
  EXPECT_EQ(chompCost(2.0, eps), 0.0);
  // C1 at 0 and eps.
  EXPECT_NEAR(chompCostDerivative(-1e-12, eps), chompCostDerivative(1e-12, eps), 1e-9);
  EXPECT_NEAR(chompCostDerivative(eps - 1e-12, eps), 0.0, 1e-9);
  for (double phi = -1.0; phi <= 1.0; phi += 0.013) {
    const double r = chompCostRoot(phi, eps);
    EXPECT_NEAR(r * r, chompCost(phi, eps), 1e-12) << phi;
    EXPECT_NEAR(chompCostDerivative(phi, eps),
                (chompCost(phi + kFdStep, eps) - chompCost(phi - kFdStep, eps)) / (2 * kFdStep),
                1e-6)
        << phi;
  }
}

TEST(ObstacleResidual, JacobianMatchesFiniteDifferences) {
  const Esdf esdf = test::makeWorld(
      {0, 0, 0}, {4, 4, 2}, 0.1,
      {test::Box{{1, 1, 0}, {1.6, 2.5, 1.2}}, test::Box{{2.5, 0.5, 0.4}, {3, 3, 2}}});
  ObstacleResidual functor{&esdf, 0.5, 0.2};
  ceres::AutoDiffCostFunction<ObstacleResidual, 1, 3> cost(new ObstacleResidual(functor));
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ux(0.5, 3.5), uz(0.1, 1.9);
  const GridGeometry& g = esdf.geometry();
  int tested[3] = {0, 0, 0};  // inside, in the band, clear
  for (int trial = 0; trial < 3000; ++trial) {
    double z[3] = {ux(rng), ux(rng), uz(rng)};
    bool near_kink = false;
    const double mins[3] = {g.min.x, g.min.y, g.min.z};
    for (int a = 0; a < 3; ++a) {
      const double u = (z[a] - mins[a]) / g.resolution - 0.5;
      near_kink |= std::abs(u - std::round(u)) < kKinkGuard;
    }
    const double phi = esdf.distance(mrpt::math::TPoint3D(z[0], z[1], z[2]));
    near_kink |= std::abs(phi - functor.epsilon) < kKinkGuard || std::abs(phi) < kKinkGuard;
    if (near_kink) continue;
    ++tested[phi < 0 ? 0 : (phi < functor.epsilon ? 1 : 2)];

    double r = 0, J[3];
    const double* params[1] = {z};
    double* jac[1] = {J};
    ASSERT_TRUE(cost.Evaluate(params, &r, jac));
    double r_check = 0;
    functor(z, &r_check);
    EXPECT_NEAR(r, r_check, kTol);
    EXPECT_NEAR(0.5 * r * r, chompCost(phi, functor.epsilon) / functor.rho, 1e-12);
    for (int a = 0; a < 3; ++a) {
      double zp[3] = {z[0], z[1], z[2]}, zm[3] = {z[0], z[1], z[2]};
      zp[a] += kFdStep;
      zm[a] -= kFdStep;
      double rp = 0, rm = 0;
      functor(zp, &rp);
      functor(zm, &rm);
      EXPECT_NEAR(J[a], (rp - rm) / (2 * kFdStep), kFdTol) << "axis " << a << " at phi=" << phi;
    }
  }
  EXPECT_GT(tested[0], 50);
  EXPECT_GT(tested[1], 50);
  EXPECT_GT(tested[2], 50);
}

}  // namespace
}  // namespace cinechaser
