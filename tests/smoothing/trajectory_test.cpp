#include <cinechaser/smoothing/PiecewisePolynomialTrajectory.h>
#include <cinechaser/smoothing/YawProfile.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace cinechaser {
namespace {

constexpr double kFdStep = 1e-5;  // [s] central-difference step
constexpr double kFdTol = 1e-6;   // relative agreement of derivatives with differences
constexpr double kExactTol = 1e-12;

PiecewisePolynomialTrajectory randomTrajectory(unsigned seed, int K, int N) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> knots{0.3};
  std::vector<Eigen::Matrix3Xd> pieces;
  for (int k = 0; k < N; ++k) {
    knots.push_back(knots.back() + 0.5 + 0.5 * (u(rng) + 1.0));
    Eigen::Matrix3Xd P(3, K + 1);
    for (int i = 0; i <= K; ++i)
      P.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng)) + Eigen::Vector3d(k, 0, 0);
    pieces.push_back(P);
  }
  return PiecewisePolynomialTrajectory(knots, pieces);
}

/// Power-basis evaluation of one piece, independent of de Casteljau:
/// x(s) = sum_i P_i C(K,i) s^i (1-s)^(K-i).
Eigen::Vector3d bernsteinSum(const Eigen::Matrix3Xd& P, double s) {
  const int K = static_cast<int>(P.cols()) - 1;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int i = 0; i <= K; ++i) {
    double c = 1;
    for (int j = 1; j <= i; ++j) c = c * (K - i + j) / j;
    x += P.col(i) * c * std::pow(s, i) * std::pow(1 - s, K - i);
  }
  return x;
}

TEST(PiecewisePolynomialTrajectory, PositionIsTheBernsteinSum) {
  const auto tr = randomTrajectory(1, 6, 3);
  for (std::size_t k = 0; k < tr.numPieces(); ++k)
    for (int s = 0; s <= 10; ++s) {
      const double t = tr.knots()[k] + tr.pieceDuration(k) * s / 10.0;
      const Eigen::Vector3d x = bernsteinSum(tr.controlPoints(k), s / 10.0);
      EXPECT_LE((tr.derivativeInPiece(k, s / 10.0, 0) - x).norm(), kExactTol);
      if (s > 0 && s < 10) {
        EXPECT_LE((tr.derivative(t, 0) - x).norm(), kExactTol);
      }
    }
  EXPECT_EQ(tr.degree(), 6);
  EXPECT_DOUBLE_EQ(tr.startTime(), 0.3);
}

TEST(PiecewisePolynomialTrajectory, HighDegreeUsesTheSameFormulas) {
  const auto tr = randomTrajectory(9, 20, 1);  // beyond the small-buffer size
  for (int s = 0; s <= 10; ++s)
    EXPECT_LE(
        (tr.derivativeInPiece(0, s / 10.0, 0) - bernsteinSum(tr.controlPoints(0), s / 10.0)).norm(),
        1e-10);
  const auto H = tr.hodographControlPoints(0, 2);
  EXPECT_LE((tr.derivativeInPiece(0, 1.0, 2) - H.col(H.cols() - 1)).norm(), 1e-6 * (1 + H.norm()));
}

TEST(PiecewisePolynomialTrajectory, DerivativesMatchFiniteDifferences) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const auto tr = randomTrajectory(seed, 5 + static_cast<int>(seed), 2);
    for (int s = 1; s < 40; ++s) {
      const double t = tr.startTime() + (tr.endTime() - tr.startTime()) * s / 40.0;
      if (std::abs(t - tr.knots()[1]) < 10 * kFdStep) continue;
      for (int order = 1; order <= 3; ++order) {
        const Eigen::Vector3d fd =
            (tr.derivative(t + kFdStep, order - 1) - tr.derivative(t - kFdStep, order - 1)) /
            (2 * kFdStep);
        const Eigen::Vector3d d = tr.derivative(t, order);
        EXPECT_LE((fd - d).norm(), kFdTol * (1 + d.norm())) << "order " << order << " t " << t;
      }
    }
  }
}

TEST(PiecewisePolynomialTrajectory, TPointAccessorsAgreeWithDerivative) {
  const auto tr = randomTrajectory(4, 6, 2);
  const double t = 1.1;
  EXPECT_NEAR(tr.position(t).x, tr.derivative(t, 0).x(), kExactTol);
  EXPECT_NEAR(tr.velocity(t).y, tr.derivative(t, 1).y(), kExactTol);
  EXPECT_NEAR(tr.acceleration(t).z, tr.derivative(t, 2).z(), kExactTol);
  EXPECT_NEAR(tr.jerk(t).x, tr.derivative(t, 3).x(), kExactTol);
  // Clamped outside [start, end].
  EXPECT_LE((tr.derivative(tr.startTime() - 5, 0) - tr.controlPoints(0).col(0)).norm(), kExactTol);
  EXPECT_LE((tr.derivative(tr.endTime() + 5, 0) - tr.controlPoints(1).col(6)).norm(), kExactTol);
}

TEST(PiecewisePolynomialTrajectory, HodographBoundsTheDerivative) {
  // Convex hull: every derivative value lies in the hull of the hodograph control points,
  // so in particular its norm is at most the largest control-point norm.
  const auto tr = randomTrajectory(5, 6, 3);
  for (int order = 0; order <= 3; ++order) {
    const double bound = tr.hodographBound(order);
    double sampled = 0;
    for (int s = 0; s <= 3000; ++s) {
      const double t = tr.startTime() + (tr.endTime() - tr.startTime()) * s / 3000.0;
      sampled = std::max(sampled, tr.derivative(t, order).norm());
    }
    EXPECT_LE(sampled, bound + kExactTol) << order;
    // End points of the hodograph are attained.
    const auto H = tr.hodographControlPoints(0, order);
    EXPECT_LE((tr.derivativeInPiece(0, 0.0, order) - H.col(0)).norm(), 1e-9);
    EXPECT_LE((tr.derivativeInPiece(0, 1.0, order) - H.col(H.cols() - 1)).norm(), 1e-9);
  }
  // Convex hull of the position control points, per axis.
  for (std::size_t k = 0; k < tr.numPieces(); ++k) {
    const auto& P = tr.controlPoints(k);
    for (int s = 0; s <= 100; ++s) {
      const Eigen::Vector3d x = tr.derivativeInPiece(k, s / 100.0, 0);
      EXPECT_TRUE((x.array() <= P.rowwise().maxCoeff().array() + kExactTol).all());
      EXPECT_TRUE((x.array() >= P.rowwise().minCoeff().array() - kExactTol).all());
    }
  }
}

TEST(PiecewisePolynomialTrajectory, RejectsBadConstruction) {
  Eigen::Matrix3Xd P = Eigen::Matrix3Xd::Zero(3, 7);
  EXPECT_THROW(PiecewisePolynomialTrajectory({0.0, 1.0, 1.0}, {P, P}), std::invalid_argument);
  EXPECT_THROW(PiecewisePolynomialTrajectory({0.0, 1.0}, {P, P}), std::invalid_argument);
  EXPECT_THROW(PiecewisePolynomialTrajectory({0.0, 1.0, 2.0}, {P, Eigen::Matrix3Xd::Zero(3, 5)}),
               std::invalid_argument);
  Eigen::Matrix3Xd bad = P;
  bad(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(PiecewisePolynomialTrajectory({0.0, 1.0}, {bad}), std::invalid_argument);
  PiecewisePolynomialTrajectory empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_THROW(empty.startTime(), std::logic_error);
}

TEST(YawProfile, InterpolatesAndReportsRate) {
  const YawProfile y({0.0, 1.0, 3.0}, {0.0, 2.0, 1.0});
  EXPECT_DOUBLE_EQ(y.yaw(0.5), 1.0);
  EXPECT_DOUBLE_EQ(y.yaw(2.0), 1.5);
  EXPECT_DOUBLE_EQ(y.yawRate(0.5), 2.0);
  EXPECT_DOUBLE_EQ(y.yawRate(2.0), -0.5);
  EXPECT_DOUBLE_EQ(y.yaw(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(y.yaw(5.0), 1.0);
  EXPECT_DOUBLE_EQ(y.yawRate(5.0), 0.0);
  EXPECT_DOUBLE_EQ(y.maxRate(), 2.0);
  EXPECT_THROW(YawProfile({0.0, 0.0}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(YawProfile({0.0}, {std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
