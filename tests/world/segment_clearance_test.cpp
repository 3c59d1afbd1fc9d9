#include <cinechaser/world/SegmentClearance.h>
#include <gtest/gtest.h>

#include "TestWorlds.h"

#include <random>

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
    double sampled = 1e9;
    constexpr int kS = 12;
    for (int i = 0; i <= kS; ++i)
      for (int j = 0; j <= kS; ++j)
        for (int k = 0; k <= kS; ++k) {
          const Eigen::Vector3d l =
              (Eigen::Vector3d(i, j, k) * (2.0 / kS) - Eigen::Vector3d::Ones())
                  .cwiseProduct(box.half_extents);
          sampled = std::min(sampled, phi(world_.collision, box.fromLocal(l)));
        }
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

}  // namespace
}  // namespace cinechaser
