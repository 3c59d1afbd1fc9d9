// The corridor QP solver's warm starts: a predicted or given working set must change the
// number of Ceres subproblems only, never the certified optimum.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "CorridorQp.h"
#include "QpReference.h"

namespace cinechaser {
namespace {

constexpr double kSameSolutionTol = 1e-7;  // [m] two certified optima of one strictly convex QP
constexpr double kCertifiedRelTol = 1e-7;  // certified objective vs the interior-point reference
constexpr int kK = 6;
constexpr double kLambda = 0.5;

CorridorQp qpOf(const SmootherInput& in) {
  std::vector<double> T;
  for (std::size_t k = 0; k + 1 < in.knots.size(); ++k) T.push_back(in.knots[k + 1] - in.knots[k]);
  std::vector<Eigen::Vector3d> viewpoints;
  for (const auto& v : in.viewpoints) viewpoints.push_back(toEigen(v));
  return buildCorridorQp(kK, 2, kLambda, T, in.boxes, toEigen(in.x0), toEigen(in.v0),
                         toEigen(in.a0), viewpoints);
}

double objective(const CorridorQp& qp, const Eigen::VectorXd& x) {
  return (qp.A * x - qp.a).squaredNorm();
}

double relGap(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

struct Case {
  int N;
  unsigned seed;
};

class CorridorQpWarmStart : public ::testing::TestWithParam<Case> {};

TEST_P(CorridorQpWarmStart, PredictionAndGuessesKeepTheCertifiedOptimum) {
  const auto c = GetParam();
  const SmootherInput in = qpref::makeCorridorCase(c.N, 0.2, c.seed);
  const CorridorQp qp = qpOf(in);
  const auto ref = qpref::buildReference(in, kK, 2, kLambda, true);
  const auto ip = qpref::solveInteriorPoint(ref);
  ASSERT_TRUE(ip.converged);
  ASSERT_GT(ip.active, 0) << "the case should have active boxes";
  const double f_ref = ref.objective(ip.x);

  QpSolveOptions cold;
  cold.predict_active_set = false;
  const QpSolution a = solveCorridorQp(qp, cold);
  const QpSolution b = solveCorridorQp(qp, QpSolveOptions{});  // predicted warm start
  for (const QpSolution* s : {&a, &b}) {
    ASSERT_TRUE(s->solved && s->certified) << s->message;
    EXPECT_FALSE(s->used_fallback);
    EXPECT_LE(relGap(objective(qp, s->x), f_ref), kCertifiedRelTol);
    EXPECT_EQ(s->working_set.size(), static_cast<std::size_t>(s->active));
    for (const auto& w : s->working_set)
      EXPECT_NEAR(s->x(w.index), w.sign * qp.h(w.index), 1e-9) << "bound " << w.index;
  }
  EXPECT_LE((a.x - b.x).cwiseAbs().maxCoeff(), kSameSolutionTol);

  // The final working set as a guess: one subproblem, the same optimum.
  QpSolveOptions exact;
  exact.initial_working_set = a.working_set;
  const QpSolution e = solveCorridorQp(qp, exact);
  ASSERT_TRUE(e.certified) << e.message;
  EXPECT_EQ(e.outer_iterations, 1);
  EXPECT_LE((e.x - a.x).cwiseAbs().maxCoeff(), kSameSolutionTol);

  // A wrong guess (every face flipped, plus indices that are out of range or fixed by the
  // initial state) still ends at the optimum.
  QpSolveOptions wrong;
  for (const auto& w : a.working_set) wrong.initial_working_set.push_back({w.index, -w.sign});
  wrong.initial_working_set.push_back({-1, 1});
  wrong.initial_working_set.push_back({qp.n, 1});
  wrong.initial_working_set.push_back({0, 1});  // P_0 of piece 1: fixed by x0
  const QpSolution w = solveCorridorQp(qp, wrong);
  ASSERT_TRUE(w.certified) << w.message;
  EXPECT_FALSE(w.used_fallback);
  EXPECT_LE((w.x - a.x).cwiseAbs().maxCoeff(), kSameSolutionTol);
}

INSTANTIATE_TEST_SUITE_P(Seeds, CorridorQpWarmStart,
                         ::testing::Values(Case{2, 11}, Case{4, 12}, Case{4, 13}, Case{4, 14},
                                           Case{6, 15}, Case{8, 16}));

/// The QP of the fixed-seed corridor case solved with `variant` (a) and with the defaults (b).
std::pair<QpSolution, QpSolution> variantAndDefault(unsigned seed, const QpSolveOptions& variant) {
  const CorridorQp qp = qpOf(qpref::makeCorridorCase(4, 0.2, seed));
  return {solveCorridorQp(qp, variant), solveCorridorQp(qp, QpSolveOptions{})};
}

TEST(CorridorQp, PredictionSavesSubproblemsOverFixedSeeds) {
  int cold_solves = 0, warm_solves = 0;
  QpSolveOptions cold;
  cold.predict_active_set = false;
  for (unsigned seed = 1000; seed < 1016; ++seed) {
    const auto [a, b] = variantAndDefault(seed, cold);
    ASSERT_TRUE(a.certified && b.certified) << "seed " << seed;
    cold_solves += a.outer_iterations;
    warm_solves += b.outer_iterations;
  }
  EXPECT_LT(warm_solves, cold_solves);
}

TEST(CorridorQp, CeresAtEveryStepFindsTheSameWorkingSetAndOptimum) {
  QpSolveOptions every_step;
  every_step.ceres_every_step = true;
  for (unsigned seed = 1000; seed < 1016; ++seed) {
    const auto [a, b] = variantAndDefault(seed, every_step);
    ASSERT_TRUE(a.certified && b.certified) << "seed " << seed;
    EXPECT_FALSE(a.used_fallback || b.used_fallback);
    EXPECT_EQ(a.outer_iterations, b.outer_iterations) << "seed " << seed;
    ASSERT_EQ(a.working_set.size(), b.working_set.size()) << "seed " << seed;
    for (std::size_t j = 0; j < a.working_set.size(); ++j) {
      EXPECT_EQ(a.working_set[j].index, b.working_set[j].index);
      EXPECT_EQ(a.working_set[j].sign, b.working_set[j].sign);
    }
    EXPECT_LE((a.x - b.x).cwiseAbs().maxCoeff(), kSameSolutionTol);
    // Ceres solves at every step, or once at the end; each solve counts the same iterations.
    EXPECT_GE(b.ceres_iterations, 1);
    EXPECT_EQ(a.ceres_iterations, b.ceres_iterations * a.outer_iterations);
  }
}

TEST(CorridorQp, NoActiveBoxNeedsOneSubproblem) {
  const CorridorQp qp = qpOf(qpref::makeCorridorCase(4, 10.0, 3));
  const QpSolution s = solveCorridorQp(qp, QpSolveOptions{});
  ASSERT_TRUE(s.certified) << s.message;
  EXPECT_EQ(s.outer_iterations, 1);
  EXPECT_EQ(s.active, 0);
  EXPECT_TRUE(s.working_set.empty());
  EXPECT_GE(s.ceres_iterations, 1);  // Ceres solves the QP without bounds
}

}  // namespace
}  // namespace cinechaser
