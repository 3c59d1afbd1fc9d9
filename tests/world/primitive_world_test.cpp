// PrimitiveWorld: the INI format (every type, strict errors) and the solids' geometry,
// checked against independent definitions of each footprint.
#include <cinechaser/world/WorldMap.h>
#include <gtest/gtest.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

constexpr double kRes = 0.05;  // [m] grid of the volume checks

PrimitiveWorld parse(const std::string& text) {
  mrpt::config::CConfigFileMemory cfg(text);
  return PrimitiveWorld::fromConfig(cfg, "test.ini");
}

void expectError(const std::string& text, std::initializer_list<std::string> parts) {
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { parse(text); }, parts)) << text;
}

/// Local footprint coordinates of p for a solid centred at (cx, cy) with yaw.
void toLocal(double cx, double cy, double yaw, double x, double y, double& lx, double& ly) {
  const double dx = x - cx, dy = y - cy;
  lx = std::cos(-yaw) * dx - std::sin(-yaw) * dy;
  ly = std::sin(-yaw) * dx + std::cos(-yaw) * dy;
}

TEST(PrimitiveWorld, ParsesEveryType) {
  const auto w = parse(
      "[bounds]\nmin = -10 -10 -1\nmax = 10 10 8\n"
      "[g]\ntype = ground\nz = 0\nthickness = 0.5\nmin = -10 -10\nmax = 10 10\n"
      "[a]\ntype = box\ncenter = 1 2\nsize = 2 4\nheight = 3\nyaw_deg = 90\nbase_z = 1\n"
      "[c]\ntype = cylinder\ncenter = -3 -3\nradius = 1.5\nheight = 2\n"
      "[l]\ntype = L\ncenter = 5 5\nsize = 4 3\nthickness = 1\nheight = 2\n"
      "[u]\ntype = U\ncenter = -5 5\nsize = 4 3\nthickness = 1\nheight = 2\n"
      "[t]\ntype = T\ncenter = 5 -5\nsize = 4 3\nthickness = 1\nheight = 2\n"
      "[k]\ntype = compound\ncenter = -6 -6\nparts = 0 0 2 1; 1 1 1 3\nheight = 4\n");
  ASSERT_EQ(w.primitives().size(), 7u);
  EXPECT_DOUBLE_EQ(w.bounds().max.z, 8.0);
  auto byName = [&](const std::string& n) -> const Primitive& {
    for (const auto& p : w.primitives())
      if (p.name == n) return p;
    throw std::runtime_error("no primitive " + n);
  };
  const auto& g = byName("g");
  EXPECT_EQ(g.type, Primitive::Type::kGround);
  EXPECT_DOUBLE_EQ(g.base_z, -0.5);
  EXPECT_DOUBLE_EQ(g.top_z, 0.0);
  const auto& a = byName("a");  // yaw 90: the 2 x 4 footprint becomes 4 x 2
  constexpr double kTol = 1e-12;
  EXPECT_NEAR(a.boundingBox().min.x, -1.0, kTol);
  EXPECT_NEAR(a.boundingBox().max.y, 3.0, kTol);
  EXPECT_NEAR(a.boundingBox().min.z, 1.0, kTol);
  EXPECT_NEAR(a.boundingBox().max.z, 4.0, kTol);
  EXPECT_TRUE(w.occupied({2.9, 2.5, 2}));
  EXPECT_FALSE(w.occupied({1.9, 3.5, 2}));
  EXPECT_FALSE(w.occupied({1, 2, 0.5}));  // below its base
  EXPECT_TRUE(w.occupied({-3 + 1.4, -3, 1}));
  EXPECT_FALSE(w.occupied({-3 + 1.1, -3 + 1.1, 1}));
  EXPECT_FALSE(byName("l").isConvex());
  EXPECT_FALSE(byName("k").isConvex());
  EXPECT_TRUE(byName("c").isConvex());
  EXPECT_TRUE(w.occupied({-6 + 1.2, -6 + 2.3, 3.9}));  // second compound part
  EXPECT_FALSE(w.occupied({-6 + 1.2, -6 + 2.3, 4.1}));
}

/// L, U and T footprints against their definitions in doc/world.md, at random points.
TEST(PrimitiveWorld, NonConvexFootprintsMatchTheirDefinitions) {
  const double sx = 5, sy = 4, t = 1.2, h = 2, cx = 1.5, cy = -2;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 4.0), yaw_d(-M_PI, M_PI);
  for (int trial = 0; trial < 20; ++trial) {
    const double yaw = yaw_d(rng);
    const Primitive L = PrimitiveWorld::lShape("l", cx, cy, sx, sy, t, h, yaw);
    const Primitive U = PrimitiveWorld::uShape("u", cx, cy, sx, sy, t, h, yaw);
    const Primitive T = PrimitiveWorld::tShape("t", cx, cy, sx, sy, t, h, yaw);
    for (int n = 0; n < 500; ++n) {
      const double x = cx + u(rng), y = cy + u(rng);
      double lx, ly;
      toLocal(cx, cy, yaw, x, y, lx, ly);
      if (std::abs(std::abs(lx) - 0.5 * sx) < 1e-9 || std::abs(std::abs(ly) - 0.5 * sy) < 1e-9)
        continue;
      const bool in_rect = std::abs(lx) <= 0.5 * sx && std::abs(ly) <= 0.5 * sy;
      const bool l_ref = in_rect && (ly <= -0.5 * sy + t || lx <= -0.5 * sx + t);
      const bool u_ref = in_rect && (ly <= -0.5 * sy + t || std::abs(lx) >= 0.5 * sx - t);
      const bool t_ref = in_rect && (ly >= 0.5 * sy - t || std::abs(lx) <= 0.5 * t);
      const mrpt::math::TPoint3D p{x, y, 1.0};
      ASSERT_EQ(L.contains(p), l_ref) << lx << " " << ly;
      ASSERT_EQ(U.contains(p), u_ref) << lx << " " << ly;
      ASSERT_EQ(T.contains(p), t_ref) << lx << " " << ly;
    }
  }
}

/// Rasterised volume = analytic volume up to the cells cut by the boundary.
TEST(PrimitiveWorld, RasterisedVolumesMatch) {
  struct Case {
    Primitive p;
    double area, perimeter;
  };
  const double t = 0.8;
  const std::vector<Case> cases = {
      {PrimitiveWorld::box("b", 0.3, -0.2, 2.0, 1.0, 1.5, 0.4), 2.0, 6.0},
      {PrimitiveWorld::cylinder("c", 0.1, 0.2, 0.9, 1.5), M_PI * 0.81, 2 * M_PI * 0.9},
      {PrimitiveWorld::lShape("l", 0, 0, 3, 2, t, 1.5, 1.0), 3 * t + 2 * t - t * t, 10},
      {PrimitiveWorld::uShape("u", 0, 0, 3, 2, t, 1.5, -0.7), 3 * t + 2 * (2 * t - t * t),
       10 + 2 * (2 - t)},
      {PrimitiveWorld::tShape("t", 0, 0, 3, 2, t, 1.5, 2.2), 3 * t + 2 * t - t * t, 10}};
  for (const auto& c : cases) {
    PrimitiveWorld w;
    w.add(c.p);
    w.setBounds({{-3, -3, 0}, {3, 3, 2}});
    RasterOptions o;
    o.resolution = kRes;
    const auto grid = WorldMap::fromPrimitives(w).rasterize(o);
    const double volume = grid.countOccupied() * kRes * kRes * kRes;
    const double height = c.p.top_z - c.p.base_z;
    // Boundary cells: at most one cell diagonal band along the perimeter, full height.
    const double tol = c.perimeter * kRes * std::sqrt(2.0) * height;
    EXPECT_NEAR(volume, c.area * height, tol) << Primitive::typeName(c.p.type);
  }
}

TEST(PrimitiveWorld, StrictErrorsNameSectionKeyAndValue) {
  const std::string box = "[b1]\ntype = box\ncenter = 0 0\nsize = 1 1\nheight = 2\n";
  expectError(box + "colour = red\n", {"test.ini", "[b1]", "unknown key 'colour'", "type box"});
  expectError("[b1]\ntype = pyramid\ncenter = 0 0\n", {"[b1] type = pyramid", "unknown type"});
  expectError("[b1]\ncenter = 0 0\n", {"[b1] type", "required"});
  expectError("[b1]\ntype = box\ncenter = 0 0\nsize = 1 1\nheight = -2\n",
              {"[b1] height = -2", "> 0"});
  expectError("[b1]\ntype = box\ncenter = 0 0\nsize = 1 1 1\nheight = 2\n",
              {"[b1] size = 1 1 1", "expected 2"});
  expectError("[b1]\ntype = box\ncenter = 0 zero\nsize = 1 1\nheight = 2\n",
              {"[b1] center", "zero"});
  expectError("[b1]\ntype = box\nsize = 1 1\nheight = 2\n", {"[b1] center", "required"});
  expectError("[b1]\ntype = box\ncenter = 0 0\nsize = 1 0\nheight = 2\n",
              {"[b1] size = 1 0", "> 0"});
  expectError("[c1]\ntype = cylinder\ncenter = 0 0\nradius = 1\nheight = 2\nyaw_deg = 10\n",
              {"[c1]", "unknown key 'yaw_deg'", "type cylinder"});
  expectError("[u1]\ntype = U\ncenter = 0 0\nsize = 2 3\nthickness = 1\nheight = 2\n",
              {"[u1] thickness = 1", "half of size x"});
  expectError("[l1]\ntype = L\ncenter = 0 0\nsize = 2 3\nthickness = 2.5\nheight = 2\n",
              {"[l1] thickness = 2.5"});
  expectError("[k1]\ntype = compound\ncenter = 0 0\nparts = 0 0 1 1; 1 1 1\nheight = 2\n",
              {"[k1] parts", "expected 4"});
  expectError("[g1]\ntype = ground\nmin = 0 0\nmax = -1 1\n", {"[g1] max = -1 1", "must exceed"});
  expectError("[bounds]\nmin = 0 0 0\nmax = 1 1 0\n" + box, {"[bounds] max = 1 1 0"});
  expectError("[bounds]\nmin = 0 0 0\nmax = 1 1 1\ncolour = red\n",
              {"[bounds]", "unknown key 'colour'"});
  expectError("[bounds]\nmin = 0 0 0\nmax = 1 1 1\n", {"test.ini", "no primitive"});
  expectError(box + "yaw_deg = inf\n", {"[b1] yaw_deg = inf"});
}

TEST(PrimitiveWorld, FileErrorsNameTheFile) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string p = (dir / "cinechaser_dup_test.ini").string();
  std::ofstream(p) << "[b1]\ntype = box\ntype = box\n";
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { PrimitiveWorld::loadFromFile(p); },
                                                  {p, "duplicate key 'type'"}));
  EXPECT_THROW(PrimitiveWorld::loadFromFile((dir / "cinechaser_missing.ini").string()),
               ConfigError);
  std::filesystem::remove(p);
}

TEST(PrimitiveWorld, ProgrammingErrorsThrowInvalidArgument) {
  PrimitiveWorld w;
  EXPECT_THROW(w.add(PrimitiveWorld::box("b", 0, 0, 1, 1, 0)), std::invalid_argument);
  EXPECT_THROW(w.add(PrimitiveWorld::cylinder("c", 0, 0, -1, 1)), std::invalid_argument);
  EXPECT_THROW(w.setBounds({{0, 0, 0}, {1, 0, 1}}), std::invalid_argument);
  EXPECT_THROW(WorldMap::fromPrimitives(w), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
