#include <cinechaser/world/SegmentClearance.h>
#include <gtest/gtest.h>

#include "TestWorlds.h"

#include <cstdio>
#include <random>
#include <utility>
#include <vector>

namespace cinechaser {
namespace {

using testing_worlds::Block;
using testing_worlds::makeWorld;

constexpr double kRound = 1e-6;      // [m] float storage / double rounding of phi
constexpr int kDenseSamples = 4000;  // samples per segment of the brute-force minimum
constexpr double kSampleGap = 2e-3;  // [m] sampled min may exceed the exact min by at most this

double phi(const Esdf& e, const Eigen::Vector3d& p) { return e.distance(toTPoint(p)); }

double sampledMin(const Esdf& e, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int n) {
  double m = 1e9;
  for (int i = 0; i <= n; ++i) m = std::min(m, phi(e, a + (b - a) * (double(i) / n)));
  return m;
}

/// Smallest phi at the (n + 1)^3 grid points of a box (its corners included).
double sampledBoxMin(const Esdf& e, const OrientedBox& box, int n) {
  double m = 1e9;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k) {
        const Eigen::Vector3d l = (Eigen::Vector3d(i, j, k) * (2.0 / n) - Eigen::Vector3d::Ones())
                                      .cwiseProduct(box.half_extents);
        m = std::min(m, phi(e, box.fromLocal(l)));
      }
  return m;
}

class ClearanceWorld : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(7);
    const Eigen::Vector3d lo(0, 0, 0), hi(6, 6, 3);
    blocks_ = testing_worlds::randomBlocks(rng, lo, hi, 14, {}, 0.0);
    world_ = makeWorld(lo, hi, 0.1, blocks_);
  }
  std::vector<Block> blocks_;
  testing_worlds::World world_;
};

TEST_F(ClearanceWorld, ExactSegmentMinimumMatchesDenseSampling) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 6.2), uz(-0.2, 3.2);
  for (int t = 0; t < 300; ++t) {
    const Eigen::Vector3d a(u(rng), u(rng), uz(rng)), b(u(rng), u(rng), uz(rng));
    const double exact = segmentMinDistance(world_.collision, a, b);
    const double sampled = sampledMin(world_.collision, a, b, kDenseSamples);
    ASSERT_LE(exact, sampled + kRound) << "trial " << t;
    ASSERT_GE(exact, sampled - kSampleGap) << "trial " << t;
  }
}

TEST_F(ClearanceWorld, DegenerateSegmentIsThePointValue) {
  const Eigen::Vector3d p(2.03, 3.71, 1.27);
  EXPECT_NEAR(segmentMinDistance(world_.collision, p, p), phi(world_.collision, p), kRound);
}

TEST_F(ClearanceWorld, ClearTestAgreesWithExactMinimum) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.0, 6.0), uz(0.2, 3.0), step(-1.5, 1.5);
  constexpr double kR = 0.3;
  int clear_count = 0;
  ClearanceStats stats;
  for (int t = 0; t < 3000; ++t) {
    const Eigen::Vector3d a(u(rng), u(rng), uz(rng));
    const Eigen::Vector3d b = a + Eigen::Vector3d(step(rng), step(rng), step(rng));
    const bool expected = segmentMinDistance(world_.collision, a, b) >= kR;
    const bool got = segmentIsClear(world_.collision, a, b, kR, std::nan(""), std::nan(""), &stats);
    ASSERT_EQ(got, expected) << "trial " << t;
    clear_count += got;
  }
  // Both outcomes and both deciders occur, so the comparison tested something.
  EXPECT_GT(clear_count, 300);
  EXPECT_LT(clear_count, 2700);
  EXPECT_GT(stats.by_balls, 100u);
  EXPECT_GT(stats.by_exact, 10u);
}

TEST_F(ClearanceWorld, LipschitzBoundHoldsAboveItsLevel) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(0.0, 6.0), uz(0.0, 3.0), step(-0.15, 0.15);
  for (double level : {0.0, 0.3}) {
    const double L = esdfLipschitz(world_.collision, level);
    for (int t = 0; t < 20000; ++t) {
      const Eigen::Vector3d a(u(rng), u(rng), uz(rng));
      const Eigen::Vector3d b = a + Eigen::Vector3d(step(rng), step(rng), step(rng));
      if (std::min(segmentMinDistance(world_.collision, a, b), 1e9) < level) continue;
      ASSERT_LE(std::abs(phi(world_.collision, a) - phi(world_.collision, b)),
                L * (a - b).norm() + kRound);
    }
  }
}

TEST_F(ClearanceWorld, CertifiedBoxesAreClearAtDenseSamples) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> u(0.5, 5.5), uz(0.5, 2.5), step(-1.5, 1.5);
  int certified = 0, refused = 0;
  for (int t = 0; t < 200; ++t) {
    const Eigen::Vector3d a(u(rng), u(rng), uz(rng));
    const Eigen::Vector3d b = a + Eigen::Vector3d(step(rng), step(rng), step(rng));
    const OrientedBox box = OrientedBox::aroundSegment(a, b, 0.2);
    const BoxClearance c = certifyBoxClearance(world_.collision, box, 0.0);
    const double sampled = sampledBoxMin(world_.collision, box, 12);
    if (c.certified) {
      ++certified;
      ASSERT_GE(c.lower_bound, 0.0);
      ASSERT_GE(sampled, c.lower_bound - kRound) << "trial " << t;
    } else {
      ++refused;
      // A refusal within budget names a box point whose phi is below the level.
      if (c.evaluations < 50000) {
        ASSERT_LT(c.witness, 0.0);
      }
    }
  }
  EXPECT_GT(certified, 20);
  EXPECT_GT(refused, 5);
}

/// The bisection with the Lipschitz bound alone (certifyBoxClearance without its grid bound and
/// its smallest piece): the reference it must agree with.
BoxClearance lipschitzBisection(const Esdf& esdf, const OrientedBox& box, double level,
                                std::size_t budget) {
  BoxClearance out;
  const double L = esdfLipschitz(esdf, level);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> stack{
      {Eigen::Vector3d::Zero(), box.half_extents}};
  double lb = 1e300;
  while (!stack.empty()) {
    const auto [c, h] = stack.back();
    stack.pop_back();
    const double v = phi(esdf, box.fromLocal(c));
    ++out.evaluations;
    if (v - L * h.norm() >= level) {
      lb = std::min(lb, v - L * h.norm());
      continue;
    }
    if (v < level || out.evaluations >= budget) {
      out.witness = v;
      return out;
    }
    int ax = 0;
    h.maxCoeff(&ax);
    Eigen::Vector3d half = h, off = Eigen::Vector3d::Zero();
    half[ax] *= 0.5;
    off[ax] = half[ax];
    stack.push_back({c - off, half});
    stack.push_back({c + off, half});
  }
  out.certified = true;
  out.lower_bound = lb;
  return out;
}

TEST_F(ClearanceWorld, CertificationAgreesWithTheLipschitzBisectionInFewerEvaluations) {
  // Random boxes, some axis-aligned (faces on the grid's planes), at levels from well below to
  // exactly phi of the box centre. Whatever the Lipschitz bisection certifies is certified in
  // no more evaluations; what it disproves is disproved; every certified lower bound holds at
  // samples; with a small budget the grid bound certifies boxes the Lipschitz bound cannot.
  constexpr std::size_t kBudget = 1000;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int both = 0, grid_only = 0, disproved = 0;
  for (int t = 0; t < 600; ++t) {
    const Eigen::Vector3d a(0.5 + 5 * u(rng), 0.5 + 5 * u(rng), 0.5 + 2 * u(rng));
    const Eigen::Vector3d b =
        a + Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 2.0 * u(rng);
    OrientedBox box = OrientedBox::aroundSegment(a, b, 0.05 + 0.3 * u(rng));
    if (t % 3 == 0) box.axes = Eigen::Matrix3d::Identity();
    const double phi_c = phi(world_.collision, box.center);
    const double level = t % 5 == 0 ? phi_c : std::min(phi_c, 0.3) * u(rng);
    const BoxClearance ref = lipschitzBisection(world_.collision, box, level, kBudget);
    const BoxClearance c = certifyBoxClearance(world_.collision, box, level, kBudget);
    if (ref.certified) {
      ++both;
      ASSERT_TRUE(c.certified) << "trial " << t;
      EXPECT_LE(c.evaluations, ref.evaluations) << "trial " << t;
    } else if (ref.evaluations < kBudget) {
      ++disproved;
      ASSERT_FALSE(c.certified) << "trial " << t;
      EXPECT_LT(c.witness, level) << "trial " << t;
    }
    if (!c.certified) continue;
    grid_only += !ref.certified;
    ASSERT_GE(c.lower_bound, level);
    ASSERT_GE(sampledBoxMin(world_.collision, box, 8), c.lower_bound - kRound) << "trial " << t;
  }
  std::printf("certified by both %d, by the grid bound only %d, disproved %d\n", both, grid_only,
              disproved);
  EXPECT_GT(both, 40);
  EXPECT_GT(disproved, 100);
  EXPECT_GT(grid_only, 0);
}

TEST_F(ClearanceWorld, BoxTouchingTheZeroLevelIsRefusedQuickly) {
  // phi is exactly 0 on the plane halfway between an occupied and a free centre. An
  // axis-aligned box lying on that plane of a wall, certified at level 0: the Lipschitz
  // bisection halves its pieces towards the plane until its whole budget is spent; the
  // certification refuses it after a few hundred evaluations.
  const Eigen::Vector3d lo(0, 0, 0), hi(2, 2, 2);
  const testing_worlds::World w = makeWorld(lo, hi, 0.1, {{{1.0, 0.0, 0.0}, {2.0, 2.0, 2.0}}});
  // The wall's face is x = 1.0; the occupied centres start at 1.05, the free ones end at 0.95.
  ASSERT_NEAR(phi(w.collision, Eigen::Vector3d(1.0, 1.0, 1.0)), 0.0, kRound);
  OrientedBox box;
  box.center = Eigen::Vector3d(1.0 - 0.05, 1.0, 1.0);
  box.half_extents = Eigen::Vector3d(0.05, 0.3, 0.3);
  const BoxClearance ref = lipschitzBisection(w.collision, box, 0.0, 50000);
  const BoxClearance c = certifyBoxClearance(w.collision, box, 0.0, 50000);
  EXPECT_FALSE(c.certified);
  EXPECT_FALSE(ref.certified);
  EXPECT_LT(c.evaluations, 5000u);
  std::printf("refused after %zu evaluations (Lipschitz bisection alone: %zu)\n", c.evaluations,
              ref.evaluations);
}

}  // namespace
}  // namespace cinechaser
