#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/SegmentClearance.h>
#include <gtest/gtest.h>

#include "EscapePath.h"

namespace cinechaser {
namespace {

constexpr double kLevelTol = 1e-6;  // [m] the search's own slack below its level
constexpr double kRSafe = 0.3;      // [m] the preplanner's default r_safe

// A solid block (x, y in [-1, 1], z in [0, 2.6]) with an L-shaped tunnel (z in [1, 2]): leg A
// along y (|x| < 0.4, y in [-0.9, 0.8]), then leg B along +x (x in [-0.4, 1.2], y in [0, 0.8])
// out of the block's +x face. From the dead end of leg A no straight line leaves the block.
struct TunnelWorld {
  Esdf esdf;
  explicit TunnelWorld(bool open = true) {
    GridGeometry g;
    g.min = {-2, -2, -0.5};
    g.resolution = 0.1;
    g.nx = 60, g.ny = 40, g.nz = 35;
    OccupancyGrid grid(g);
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const auto c = g.cellCenter(i, j, k);
          const bool block = std::abs(c.x) < 1 && std::abs(c.y) < 1 && c.z > 0 && c.z < 2.6;
          const bool tube = c.z > 1 && c.z < 2;
          const bool leg_a = std::abs(c.x) < 0.4 && c.y > -0.9 && c.y < 0.8;
          const bool leg_b = c.x > -0.4 && c.x < (open ? 1.2 : 0.8) && c.y > 0 && c.y < 0.8;
          if (block && !(tube && (leg_a || leg_b))) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
        }
    esdf = Esdf::compute(grid);
  }
};

const Eigen::Vector3d kDeadEnd(0.0, -0.5, 1.5);

EscapeSearch outOfTheBlock(const Esdf& esdf) {
  EscapeSearch s;
  s.step = 0.1;
  s.radius = 3.0;
  s.goal = kRSafe + 0.05;
  s.level = std::min(kRSafe, esdf.distance(toTPoint(kDeadEnd)));
  s.accept = [](const Eigen::Vector3d& q) { return q.x() > 1.2; };
  return s;
}

TEST(EscapePath, BendsRoundTheCornerOfATunnelAndKeepsItsClearance) {
  const TunnelWorld w;
  const EscapeSearch s = outOfTheBlock(w.esdf);
  ASSERT_GE(w.esdf.distance(toTPoint(kDeadEnd)), kRSafe - kLevelTol);
  const std::vector<Eigen::Vector3d> path = escapePath(w.esdf, kDeadEnd, s);
  ASSERT_GE(path.size(), 3u) << "no path, or a straight one out of a bent tunnel";
  EXPECT_LT((path.front() - kDeadEnd).norm(), 1e-12);
  EXPECT_TRUE(s.accept(path.back()));
  EXPECT_GE(w.esdf.distance(toTPoint(path.back())), s.goal);
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    EXPECT_GE(segmentMinDistance(w.esdf, path[i], path[i + 1]), s.level - kLevelTol)
        << "piece " << i;
  // The premise: the straight chord from the dead end to the end is not clear.
  EXPECT_LT(segmentMinDistance(w.esdf, kDeadEnd, path.back()), s.level);
  // Straightened: far fewer pieces than lattice steps (about 2.5 m at 0.1 m).
  EXPECT_LE(path.size(), 6u);
}

TEST(EscapePath, IsEmptyWhenNoPointQualifiesOrTheStartIsBelowTheLevel) {
  const TunnelWorld closed(false);
  EXPECT_TRUE(escapePath(closed.esdf, kDeadEnd, outOfTheBlock(closed.esdf)).empty());
  const TunnelWorld w;
  EscapeSearch s = outOfTheBlock(w.esdf);
  s.level = w.esdf.distance(toTPoint(kDeadEnd)) + 0.01;
  EXPECT_TRUE(escapePath(w.esdf, kDeadEnd, s).empty());
  // Without the acceptance test the nearest point at phi >= goal is inside the tunnel.
  s = outOfTheBlock(w.esdf);
  s.accept = nullptr;
  const std::vector<Eigen::Vector3d> inside = escapePath(w.esdf, kDeadEnd, s);
  ASSERT_FALSE(inside.empty());
  EXPECT_LT(inside.back().x(), 1.0);
}

}  // namespace
}  // namespace cinechaser
