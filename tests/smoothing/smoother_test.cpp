#include <cinechaser/smoothing/Smoother.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ErrorMessages.h"
#include "QpReference.h"

namespace cinechaser {
namespace {

using qpref::buildReference;
using qpref::makeCorridorCase;

constexpr double kEqualityTol =
    1e-6;  // [m, m/s, ...] equality residual a certified solution must meet
constexpr double kObjectiveRelTol = 1e-3;  // required gap to the exact optimum
constexpr double kCertifiedRelTol = 1e-7;  // a certified optimum matches the reference this well
constexpr double kPositionTol = 1e-6;      // [m] trajectory vs the KKT reference
constexpr double kContainTol = 1e-9;       // [m] rounding allowed outside a face
constexpr int kDenseSamples = 1000;        // per piece

SmootherOptions defaults() { return SmootherOptions{}; }

double relGap(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

void expectNoTrajectory(const SmootherResult& r) {
  EXPECT_FALSE(r.usable());
  EXPECT_TRUE(r.trajectory.empty());
  EXPECT_TRUE(r.yaw.empty());
  EXPECT_FALSE(r.message.empty());
}

struct CaseParam {
  int N;
  int K;
  bool jerk_continuity;
  unsigned seed;
};

class SmootherCases : public ::testing::TestWithParam<CaseParam> {};

TEST_P(SmootherCases, TightCorridorMatchesInteriorPointReference) {
  const auto p = GetParam();
  const SmootherInput in = makeCorridorCase(p.N, 0.2, p.seed);
  SmootherOptions o = defaults();
  o.K = p.K;
  o.jerk_continuity = p.jerk_continuity;
  o.max_speed = o.max_acceleration = 100;  // limits are tested elsewhere
  for (const auto method :
       {SmootherOptions::Method::kActiveSet, SmootherOptions::Method::kAugmentedLagrangian}) {
    o.method = method;
    const SmootherResult r = smooth(in, o);
    ASSERT_EQ(r.status, SmootherStatus::kOptimal) << toString(method) << ": " << r.message;
    EXPECT_TRUE(r.certified);
    if (method == SmootherOptions::Method::kActiveSet) {
      EXPECT_FALSE(r.used_fallback);
    }
    EXPECT_LE(r.equality_residual, kEqualityTol);
    EXPECT_GE(r.containment_margin, -kContainTol);

    const auto ref = buildReference(in, p.K, p.jerk_continuity ? 3 : 2, o.lambda, true);
    const auto ip = qpref::solveInteriorPoint(ref);
    ASSERT_TRUE(ip.converged);
    EXPECT_GT(ip.active, 0) << "case should exercise active boxes";
    const double f_ref = ref.objective(ip.x);
    EXPECT_LE(relGap(r.objective, f_ref), kObjectiveRelTol);
    EXPECT_LE(relGap(r.objective, f_ref), kCertifiedRelTol)
        << toString(method) << " " << r.objective << " vs " << f_ref;
    // The objective reported equals the reference formula evaluated on our curve.
    const Eigen::VectorXd c = qpref::toMonomial(ref, r.trajectory);
    EXPECT_LE(relGap(ref.objective(c), r.objective), kCertifiedRelTol);
    EXPECT_LE(relGap(ref.jerkIntegral(c), r.jerk_integral), kCertifiedRelTol);
    EXPECT_GT(r.active_constraints, 0);
  }
}

TEST_P(SmootherCases, ContinuityInitialStateAndContainment) {
  const auto p = GetParam();
  const SmootherInput in = makeCorridorCase(p.N, 0.2, p.seed + 100);
  SmootherOptions o = defaults();
  o.K = p.K;
  o.jerk_continuity = p.jerk_continuity;
  o.max_speed = o.max_acceleration = 100;
  const SmootherResult r = smooth(in, o);
  ASSERT_TRUE(r.usable()) << r.message;
  const auto& tr = r.trajectory;
  // Initial state met exactly.
  EXPECT_LE((tr.derivative(in.knots[0], 0) - toEigen(in.x0)).norm(), kEqualityTol);
  EXPECT_LE((tr.derivative(in.knots[0], 1) - toEigen(in.v0)).norm(), kEqualityTol);
  EXPECT_LE((tr.derivative(in.knots[0], 2) - toEigen(in.a0)).norm(), kEqualityTol);
  // Continuity to the stated order at every inner knot, from both one-sided limits.
  const int order = p.jerk_continuity ? 3 : 2;
  for (std::size_t k = 0; k + 1 < tr.numPieces(); ++k)
    for (int j = 0; j <= order; ++j)
      EXPECT_LE((tr.derivativeInPiece(k, 1.0, j) - tr.derivativeInPiece(k + 1, 0.0, j)).norm(),
                kEqualityTol)
          << "knot " << k + 1 << " derivative " << j;
  // Containment: proven by the control points, confirmed by dense samples.
  for (std::size_t k = 0; k < tr.numPieces(); ++k) {
    const auto& box = in.boxes[k];
    const auto& P = tr.controlPoints(k);
    for (Eigen::Index i = 0; i < P.cols(); ++i) EXPECT_TRUE(box.contains(P.col(i), kContainTol));
    for (int s = 0; s <= kDenseSamples; ++s) {
      const double t = tr.knots()[k] + tr.pieceDuration(k) * s / kDenseSamples;
      const Eigen::Vector3d x = tr.derivativeInPiece(k, static_cast<double>(s) / kDenseSamples, 0);
      ASSERT_TRUE(box.contains(x, kContainTol)) << "piece " << k << " t " << t;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sweep, SmootherCases,
                         ::testing::Values(CaseParam{1, 6, false, 1}, CaseParam{2, 6, false, 2},
                                           CaseParam{4, 6, false, 3}, CaseParam{4, 6, false, 4},
                                           CaseParam{4, 6, true, 5}, CaseParam{4, 5, false, 6},
                                           CaseParam{6, 7, true, 7}, CaseParam{8, 6, false, 8}));

TEST(Smoother, NoActiveBoxEqualsKktSolution) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const SmootherInput in = makeCorridorCase(4, 10.0, seed);
    SmootherOptions o = defaults();
    o.max_speed = o.max_acceleration = 100;
    const SmootherResult r = smooth(in, o);
    ASSERT_EQ(r.status, SmootherStatus::kOptimal) << r.message;
    EXPECT_EQ(r.active_constraints, 0);
    const auto ref = buildReference(in, o.K, 2, o.lambda, false);
    const Eigen::VectorXd c = qpref::solveKkt(ref);
    EXPECT_LE(relGap(r.objective, ref.objective(c)), kCertifiedRelTol);
    for (int k = 0; k < ref.N; ++k)
      for (int s = 0; s <= 20; ++s) {
        const double u = ref.T[static_cast<std::size_t>(k)] * s / 20.0;
        const Eigen::Vector3d x =
            r.trajectory.derivativeInPiece(static_cast<std::size_t>(k), s / 20.0, 0);
        EXPECT_LE((x - ref.position(c, k, u)).norm(), kPositionTol);
      }
  }
}

TEST(Smoother, JerkIntegralMatchesQuadrature) {
  const SmootherInput in = makeCorridorCase(4, 0.2, 11);
  const SmootherResult r = smooth(in, defaults());
  ASSERT_TRUE(r.usable()) << r.message;
  // 5-point Gauss-Legendre is exact for |jerk|^2 (degree 2(K-3) = 6).
  const double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                        0.9061798459386640};
  const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                        0.4786286704993665, 0.2369268850561891};
  double integral = 0;
  for (std::size_t k = 0; k < r.trajectory.numPieces(); ++k) {
    const double T = r.trajectory.pieceDuration(k);
    for (int i = 0; i < 5; ++i)
      integral +=
          0.5 * T * wg[i] * r.trajectory.derivativeInPiece(k, 0.5 * (xg[i] + 1.0), 3).squaredNorm();
  }
  EXPECT_LE(relGap(r.jerk_integral, integral), 1e-10);
  double wp = 0;
  for (std::size_t k = 0; k < in.viewpoints.size(); ++k)
    wp += (r.trajectory.derivative(in.knots[k + 1], 0) - toEigen(in.viewpoints[k])).squaredNorm();
  EXPECT_LE(relGap(r.waypoint_error, wp), 1e-10);
  EXPECT_NEAR(r.objective, r.jerk_integral + 0.5 * r.waypoint_error, 1e-12 * (1 + r.objective));
}

TEST(Smoother, LargeLambdaPassesThroughViewpoints) {
  const SmootherInput in = makeCorridorCase(4, 0.2, 21);
  double previous = std::numeric_limits<double>::infinity();
  double last_max = 0;
  for (const double lambda : {0.05, 0.5, 5.0, 50.0, 500.0, 5e4, 5e6}) {
    SmootherOptions o = defaults();
    o.lambda = lambda;
    o.max_speed = o.max_acceleration = 100;
    const SmootherResult r = smooth(in, o);
    ASSERT_EQ(r.status, SmootherStatus::kOptimal) << "lambda " << lambda << ": " << r.message;
    EXPECT_LT(r.waypoint_error, previous) << "lambda " << lambda;
    previous = r.waypoint_error;
    last_max = 0;
    for (std::size_t k = 0; k < in.viewpoints.size(); ++k)
      last_max = std::max(
          last_max,
          (r.trajectory.derivative(in.knots[k + 1], 0) - toEigen(in.viewpoints[k])).norm());
  }
  EXPECT_LT(last_max, 1e-4);  // [m] error ~ 1/lambda; ~1e-5 m expected at lambda = 5e6
}

SmootherInput fastCase() {
  // 3 m per 1 s segments: the optimum exceeds 2 m/s.
  return makeCorridorCase(4, 5.0, 31, 1.0, 3.0, 0.5);
}

TEST(Smoother, LimitsReported) {
  SmootherOptions o = defaults();
  o.max_speed = 2.0;
  o.max_acceleration = 100;
  o.limit_policy = SmootherOptions::LimitPolicy::kReport;
  const SmootherResult r = smooth(fastCase(), o);
  ASSERT_EQ(r.status, SmootherStatus::kLimitsExceeded) << r.message;
  EXPECT_TRUE(r.usable());
  EXPECT_GT(r.max_speed, o.max_speed);
  EXPECT_DOUBLE_EQ(r.time_scale, 1.0);
  EXPECT_NE(r.message.find("speed bound"), std::string::npos);
}

TEST(Smoother, LimitsMetByTimeRescaling) {
  const SmootherInput in = fastCase();
  SmootherOptions o = defaults();
  o.max_speed = 2.0;
  o.max_acceleration = 3.0;
  o.limit_policy = SmootherOptions::LimitPolicy::kRescaleTime;
  const SmootherResult r = smooth(in, o);
  ASSERT_EQ(r.status, SmootherStatus::kOptimalTimeRescaled) << r.message;
  EXPECT_GT(r.time_scale, 1.0);
  EXPECT_LE(r.max_speed, o.max_speed);
  EXPECT_LE(r.max_acceleration, o.max_acceleration);
  EXPECT_NEAR(r.trajectory.endTime() - r.trajectory.startTime(),
              r.time_scale * (in.knots.back() - in.knots.front()), 1e-12);
  const auto& tr = r.trajectory;
  for (int s = 0; s <= 4000; ++s) {
    const double t = tr.startTime() + (tr.endTime() - tr.startTime()) * s / 4000.0;
    ASSERT_LE(tr.derivative(t, 1).norm(), o.max_speed);
    ASSERT_LE(tr.derivative(t, 2).norm(), o.max_acceleration);
  }
  EXPECT_LE((tr.derivative(tr.startTime(), 1) - toEigen(in.v0)).norm(), kEqualityTol);
}

TEST(Smoother, InitialStateOverLimitIsReported) {
  SmootherInput in = makeCorridorCase(4, 5.0, 32);
  in.v0 = {2.5, 0, 0};
  SmootherOptions o = defaults();
  o.max_speed = 2.0;
  const SmootherResult r = smooth(in, o);
  ASSERT_EQ(r.status, SmootherStatus::kLimitsExceeded) << r.message;
  EXPECT_NE(r.message.find("initial state itself"), std::string::npos) << r.message;
}

/// Chaser hovering near the origin (wide boxes), target on a circle of radius 3 m.
SmootherInput circleCase(double omega, double duration) {
  SmootherInput in;
  in.x0 = {0, 0, 1.5};
  const int N = 4;
  in.knots = {0.0};
  for (int k = 0; k < N; ++k) {
    in.knots.push_back(duration * (k + 1) / N);
    in.viewpoints.push_back({0.1 * (k + 1), 0, 1.5});
    OrientedBox b;
    b.center = Eigen::Vector3d(0, 0, 1.5);
    b.half_extents = Eigen::Vector3d(2, 2, 2);
    in.boxes.push_back(b);
  }
  std::vector<double> times;
  std::vector<mrpt::math::TPoint3D> pts;
  for (int i = 0; i <= 400; ++i) {
    const double t = duration * i / 400.0;
    times.push_back(t);
    pts.push_back({3 * std::cos(omega * t), 3 * std::sin(omega * t), 0.5});
  }
  in.target = PiecewiseLinearTrajectory(times, pts);
  return in;
}

double bearing(const SmootherResult& r, const SmootherInput& in, double t) {
  const auto p = in.target.position(t);
  const Eigen::Vector3d c = r.trajectory.derivative(t, 0);
  return std::atan2(p.y - c.y(), p.x - c.x());
}

TEST(Smoother, YawPointsAtTargetAndUnwraps) {
  const SmootherInput in = circleCase(1.0, 8.0);  // 8 rad of bearing change: crosses +-pi
  SmootherOptions o = defaults();
  o.max_yaw_rate = 3.0;
  const SmootherResult r = smooth(in, o);
  ASSERT_TRUE(r.usable()) << r.message;
  EXPECT_FALSE(r.yaw_rate_limited);
  const auto& times = r.yaw.times();
  for (std::size_t i = 0; i < times.size(); ++i)
    EXPECT_NEAR(std::remainder(r.yaw.samples()[i] - bearing(r, in, times[i]), 2 * M_PI), 0.0, 1e-9);
  for (std::size_t i = 1; i < times.size(); ++i)  // unwrapped: no 2 pi jumps
    EXPECT_LT(std::abs(r.yaw.samples()[i] - r.yaw.samples()[i - 1]),
              o.max_yaw_rate * o.yaw_sample_dt + 1e-12);
  EXPECT_GT(r.yaw.yaw(in.knots.back()) - r.yaw.yaw(0.0), 6.0);
  EXPECT_LE(r.yaw_max_error, 1e-9);
}

TEST(Smoother, YawRespectsRateLimit) {
  const SmootherInput in = circleCase(2.0, 4.0);  // bearing turns at ~2 rad/s
  SmootherOptions o = defaults();
  o.max_yaw_rate = 1.0;
  const SmootherResult r = smooth(in, o);
  ASSERT_TRUE(r.usable()) << r.message;
  EXPECT_TRUE(r.yaw_rate_limited);
  EXPECT_LE(r.yaw_max_rate, o.max_yaw_rate * (1 + 1e-12));
  for (int s = 0; s <= 2000; ++s) {
    const double t = 4.0 * s / 2000.0;
    ASSERT_LE(std::abs(r.yaw.yawRate(t)), o.max_yaw_rate * (1 + 1e-12));
    const double h = 1e-4;  // finite differences of yaw(t) obey the limit too
    if (t > h && t < 4.0 - h) {
      EXPECT_LE(std::abs((r.yaw.yaw(t + h) - r.yaw.yaw(t - h)) / (2 * h)),
                o.max_yaw_rate * (1 + 1e-9));
    }
  }
  EXPECT_GT(r.yaw_max_error, 0.1);
}

TEST(Smoother, YawStartsAtInitialYawAndConverges) {
  SmootherInput in = circleCase(0.1, 4.0);
  in.initial_yaw = M_PI / 2 + 0.5;  // bearing at t0 is ~0
  SmootherOptions o = defaults();
  o.max_yaw_rate = 1.0;
  const SmootherResult r = smooth(in, o);
  ASSERT_TRUE(r.usable()) << r.message;
  EXPECT_DOUBLE_EQ(r.yaw.yaw(0.0), *in.initial_yaw);
  EXPECT_NEAR(r.yaw.yawRate(0.01), -1.0, 1e-9);  // turning toward the target at the limit
  EXPECT_NEAR(std::remainder(r.yaw.yaw(4.0) - bearing(r, in, 4.0), 2 * M_PI), 0.0, 1e-9);
}

TEST(Smoother, GimbalPitchFollowsTheDepressionWithinRangeAndRate) {
  SmootherInput in = circleCase(1.0, 4.0);
  CameraOptions cam;
  cam.gimbal = true;
  cam.gimbal_rate = 0.5;
  cam.gimbal_pitch_max = 30.0 * M_PI / 180;
  in.camera = &cam;
  in.initial_pitch = 0.0;
  const SmootherResult r = smooth(in, defaults());
  ASSERT_TRUE(r.usable()) << r.message;
  ASSERT_FALSE(r.pitch.empty());
  EXPECT_DOUBLE_EQ(r.pitch.yaw(0.0), 0.0);
  EXPECT_LE(r.pitch_max_rate, cam.gimbal_rate * (1 + 1e-12));
  const auto& times = r.pitch.times();
  int reached = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double p = r.pitch.samples()[i];
    EXPECT_GE(p, cam.gimbal_pitch_min - 1e-12);
    EXPECT_LE(p, cam.gimbal_pitch_max + 1e-12);
    const auto q = in.target.position(times[i]);
    const Eigen::Vector3d c = r.trajectory.derivative(times[i], 0);
    const double want = std::clamp(std::atan2(c.z() - q.z, std::hypot(q.x - c.x(), q.y - c.y())),
                                   cam.gimbal_pitch_min, cam.gimbal_pitch_max);
    if (std::abs(p - want) < 1e-9) ++reached;
  }
  EXPECT_GT(reached, static_cast<int>(times.size()) / 2);  // it catches up and then follows
  // A fixed camera gets no pitch profile.
  cam.gimbal = false;
  EXPECT_TRUE(smooth(in, defaults()).pitch.empty());
}

TEST(Smoother, ThirdsFramingTurnsTheYawOffTheBearing) {
  SmootherInput in = circleCase(1.0, 4.0);
  CameraOptions cam;
  cam.framing = CameraOptions::Framing::kThirds;
  in.camera = &cam;
  SmootherOptions o = defaults();
  o.max_yaw_rate = 3.0;
  const SmootherResult r = smooth(in, o);
  ASSERT_TRUE(r.usable()) << r.message;
  const auto& times = r.yaw.times();
  for (std::size_t i = 1; i < times.size(); ++i)
    EXPECT_NEAR(
        std::remainder(r.yaw.samples()[i] - bearing(r, in, times[i]) + cam.desiredLeft(), 2 * M_PI),
        0.0, 1e-9);
}

TEST(Smoother, BadInputGetsStatusNotNaN) {
  const SmootherInput good = makeCorridorCase(4, 0.2, 41);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    SmootherInput in = good;
    in.knots[2] = in.knots[1];
    const auto r = smooth(in, defaults());
    EXPECT_EQ(r.status, SmootherStatus::kInvalidKnots);
    expectNoTrajectory(r);
  }
  {
    SmootherInput in = good;
    std::swap(in.knots[2], in.knots[3]);
    const auto r = smooth(in, defaults());
    EXPECT_EQ(r.status, SmootherStatus::kInvalidKnots);
    expectNoTrajectory(r);
  }
  {
    SmootherInput in = good;
    in.x0 = {0, 0.5, 1.5};  // 0.5 m off a 0.2 m corridor
    const auto r = smooth(in, defaults());
    EXPECT_EQ(r.status, SmootherStatus::kInitialStateOutsideCorridor);
    expectNoTrajectory(r);
  }
  {
    SmootherInput in = good;
    in.boxes[1].half_extents.y() = 0.0;
    const auto r = smooth(in, defaults());
    EXPECT_EQ(r.status, SmootherStatus::kDegenerateBox);
    expectNoTrajectory(r);
  }
  {
    SmootherInput in = good;
    in.boxes[2].axes.col(0) *= 2.0;
    const auto r = smooth(in, defaults());
    EXPECT_EQ(r.status, SmootherStatus::kDegenerateBox);
    expectNoTrajectory(r);
  }
  for (int which = 0; which < 5; ++which) {
    SmootherInput in = good;
    if (which == 0) in.x0.x = nan;
    if (which == 1) in.v0.z = nan;
    if (which == 2) in.viewpoints[3].y = nan;
    if (which == 3) in.knots[1] = nan;
    if (which == 4) in.boxes[0].center.z() = nan;
    const auto r = smooth(in, defaults());
    EXPECT_EQ(r.status, SmootherStatus::kNonFiniteInput) << which;
    expectNoTrajectory(r);
  }
  {
    SmootherInput in = good;
    in.v0 = {0, 3.0, 0};  // first control points leave the 0.2 m corridor sideways
    const auto r = smooth(in, defaults());
    EXPECT_EQ(r.status, SmootherStatus::kInfeasible);
    expectNoTrajectory(r);
  }
}

TEST(Smoother, DisjointBoxesAreInfeasible) {
  // Box 2 is shifted 1 m sideways, so the knot point cannot lie in both boxes.
  SmootherInput in = makeCorridorCase(3, 0.2, 43);
  in.boxes[1].center += 1.0 * in.boxes[1].axes.col(1);
  const auto r = smooth(in, defaults());
  EXPECT_EQ(r.status, SmootherStatus::kInfeasible) << r.message;
  expectNoTrajectory(r);
  EXPECT_FALSE(r.used_fallback);  // proven by the dual active set, no AL loop needed
}

TEST(Smoother, SizeMismatchThrows) {
  SmootherInput in = makeCorridorCase(4, 0.2, 42);
  in.viewpoints.pop_back();
  EXPECT_THROW(smooth(in, defaults()), std::invalid_argument);
  SmootherInput empty;
  EXPECT_THROW(smooth(empty, defaults()), std::invalid_argument);
}

TEST(Smoother, StatusNames) {
  EXPECT_STREQ(toString(SmootherStatus::kOptimal), "optimal");
  EXPECT_STREQ(toString(SmootherStatus::kInitialStateOutsideCorridor),
               "initial_state_outside_corridor");
}

TEST(Smoother, InvalidOptionsThrowConfigError) {
  SmootherOptions bad = defaults();
  bad.K = 3;
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(
      [&] { smooth(makeCorridorCase(4, 0.2, 42), bad); }, {"[smoother] K = 3"}));
}

TEST(Smoother, InitialControlPointsMatchTheInitialState) {
  // The first piece's derivatives at t = 0 are K/T (P1 - P0) and K(K-1)/T^2 (P2 - 2 P1 + P0).
  const Eigen::Vector3d x0(1, 2, 3), v0(0.5, -1, 0.25), a0(-2, 0.5, 1);
  constexpr double kT1 = 0.8;
  constexpr int kK = 6;
  const auto P = initialControlPoints(x0, v0, a0, kT1, kK);
  EXPECT_LT((P[0] - x0).norm(), kEqualityTol);
  EXPECT_LT((kK / kT1 * (P[1] - P[0]) - v0).norm(), kEqualityTol);
  EXPECT_LT((kK * (kK - 1) / (kT1 * kT1) * (P[2] - 2 * P[1] + P[0]) - a0).norm(), kEqualityTol);
}

}  // namespace
}  // namespace cinechaser
