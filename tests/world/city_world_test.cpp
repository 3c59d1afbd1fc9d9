// The default world share/worlds/city.ini: the properties doc/world.md promises, checked on
// its rasterisation, plus a PNG top view (build/world/city_top.png) to inspect it.
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/Visibility.h>
#include <cinechaser/world/WorldMap.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

namespace cinechaser {
namespace {

constexpr double kRes = 0.1;             // [m] grid of the checks
constexpr double kTargetHeight = 0.3;    // [m] ground robot; the line of sight aims at its top
constexpr double kRouteClearance = 0.7;  // [m] minimum horizontal clearance of the route
constexpr double kSafe = 0.3;            // [m] r_safe of the paper's Table II
constexpr double kDl = 1.0, kDu = 4.0;   // [m] viewpoint distance bounds (Table II)
constexpr double kHiddenFraction =
    0.2;  // a spot hides the target from a fifth of the viewpoints (open streets: mostly < 10 %)
constexpr double kGoodPsi = 0.3;         // [m] ... while some viewpoint still sees it this well
constexpr double kSpotSeparation = 3.0;  // [m] along the route between counted spots

// The suggested target route of doc/world.md (z = 0).
const std::vector<mrpt::math::TPoint3D> kRoute = {
    {-12.5, -12.5, 0}, {0, -12.5, 0}, {0, 2.2, 0}, {11.5, 2.2, 0}, {11.5, 11.5, 0}};

struct City {
  WorldMap map = WorldMap::loadPrimitives(std::string(CINECHASER_SHARE_DIR) + "/worlds/city.ini");
  OccupancyGrid collision, visibility;
  Esdf phi_collision, phi_visibility;
  City() {
    RasterOptions c;
    c.resolution = kRes;
    collision = map.rasterize(c);
    RasterOptions v = c;
    v.ignore_below_z = 0.0;  // the ground slab lies below z = 0
    visibility = map.rasterize(v);
    phi_collision = Esdf::compute(collision);
    phi_visibility = Esdf::compute(visibility);
  }
};

const City& city() {
  static const City c;
  return c;
}

std::vector<mrpt::math::TPoint3D> sampleRoute(double step, double z, std::vector<double>* arc) {
  std::vector<mrpt::math::TPoint3D> out;
  double s = 0;
  for (std::size_t k = 0; k + 1 < kRoute.size(); ++k) {
    const auto a = kRoute[k], b = kRoute[k + 1];
    const double len = (b - a).norm();
    const int n = static_cast<int>(std::ceil(len / step));
    for (int i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / n;
      out.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), z});
      if (arc) arc->push_back(s + t * len);
    }
    s += len;
  }
  out.push_back({kRoute.back().x, kRoute.back().y, z});
  if (arc) arc->push_back(s);
  return out;
}

/// Viewpoints at horizontal radii 1.5/2.5/3.5 m, heights 1..4 m, 24 azimuths, within
/// [d_l, d_u] of the target and at least r_safe from obstacles.
std::vector<mrpt::math::TPoint3D> viewpoints(const mrpt::math::TPoint3D& target) {
  std::vector<mrpt::math::TPoint3D> out;
  for (double r : {1.5, 2.5, 3.5})
    for (double h : {1.0, 2.0, 3.0, 4.0})
      for (int a = 0; a < 24; ++a) {
        const double ang = a * 2 * M_PI / 24;
        const mrpt::math::TPoint3D v{target.x + r * std::cos(ang), target.y + r * std::sin(ang), h};
        const double d = (v - target).norm();
        if (d < kDl || d > kDu || !city().phi_collision.contains(v)) continue;
        if (city().phi_collision.distance(v) < kSafe) continue;
        out.push_back(v);
      }
  return out;
}

struct SpotStats {
  double hidden_fraction = 0;
  double best_psi = -1;
};

SpotStats spotStats(const mrpt::math::TPoint3D& target) {
  const auto views = viewpoints(target);
  SpotStats s;
  if (views.empty()) return s;
  int hidden = 0;
  for (const auto& v : views) {
    const double psi = visibility(city().phi_visibility, v, target);
    if (psi <= 0) ++hidden;
    s.best_psi = std::max(s.best_psi, psi);
  }
  s.hidden_fraction = static_cast<double>(hidden) / views.size();
  return s;
}

TEST(CityWorld, HasTheRequiredBuildings) {
  const auto& prims = city().map.primitives().primitives();
  int buildings = 0, non_convex = 0, ground = 0;
  for (const auto& p : prims) {
    if (p.type == Primitive::Type::kGround) {
      ++ground;
      continue;
    }
    if (p.base_z != 0.0) continue;  // not a building standing on the ground
    ++buildings;
    const double h = p.top_z - p.base_z;
    EXPECT_GE(h, 1.5) << p.name;
    EXPECT_LE(h, 6.0) << p.name;
    if (!p.isConvex()) ++non_convex;
  }
  EXPECT_GE(buildings, 12);
  EXPECT_GE(non_convex, 4);
  EXPECT_EQ(ground, 1);
  const auto b = city().map.bounds();
  EXPECT_NEAR(b.max.x - b.min.x, 30.0, 1.0);
  EXPECT_NEAR(b.max.y - b.min.y, 30.0, 1.0);
}

TEST(CityWorld, RouteKeepsClearOfBuildings) {
  for (const auto& p : sampleRoute(0.05, kTargetHeight, nullptr)) {
    ASSERT_TRUE(city().phi_visibility.contains(p)) << p.asString();
    // Without the floor, phi at target height is the horizontal clearance to walls.
    EXPECT_GE(city().phi_visibility.distance(p), kRouteClearance) << p.asString();
    EXPECT_EQ(city().collision.cellAt(p), OccupancyGrid::kFree) << p.asString();
  }
}

/// Free width across a passage: contiguous free cells at height 0.5 m through `c` along `dir`.
double freeWidth(const mrpt::math::TPoint3D& c, double dx, double dy) {
  double width = 0;
  for (int sign : {-1, 1})
    for (double s = 0.5 * kRes;; s += kRes) {
      const mrpt::math::TPoint3D p{c.x + sign * s * dx, c.y + sign * s * dy, 0.5};
      if (city().collision.cellAt(p, OccupancyGrid::kOccupied) != OccupancyGrid::kFree) break;
      width += kRes;
    }
  return width;
}

TEST(CityWorld, HasPassagesTwoToThreeMetresWide) {
  struct Passage {
    const char* name;
    mrpt::math::TPoint3D centre;
    double dx, dy;
  };
  const Passage passages[] = {{"central alley", {0, -8, 0}, 1, 0},
                              {"middle street", {-2.2, 2.2, 0}, 0, 1},
                              {"middle street at b07", {4.6, 2.2, 0}, 0, 1},
                              {"b01-b03 passage", {-9.8, -4, 0}, 0, 1},
                              {"b01-b02 passage", {-4.4, -10, 0}, 1, 0},
                              {"b03-b04 passage", {-4.4, -1, 0}, 1, 0},
                              {"b09-b10 passage", {2.4, 7.5, 0}, 1, 0},
                              {"b10-b11 passage", {7, 6, 0}, 1, 0},
                              {"east avenue at the hedge", {11.2, 6.5, 0}, 1, 0}};
  for (const auto& p : passages) {
    const double w = freeWidth(p.centre, p.dx, p.dy);
    EXPECT_GE(w, 2.0 - kRes) << p.name;
    EXPECT_LE(w, 3.0 + kRes) << p.name;
  }
}

std::vector<mrpt::math::TPoint3D> hiddenSpots(std::vector<SpotStats>* stats) {
  std::vector<double> arc;
  const auto route = sampleRoute(0.25, kTargetHeight, &arc);
  std::vector<mrpt::math::TPoint3D> spots;
  double last = -1e9;
  for (std::size_t i = 0; i < route.size(); ++i) {
    const SpotStats s = spotStats(route[i]);
    if (s.hidden_fraction >= kHiddenFraction && s.best_psi >= kGoodPsi &&
        arc[i] - last >= kSpotSeparation) {
      spots.push_back(route[i]);
      if (stats) stats->push_back(s);
      last = arc[i];
    }
  }
  return spots;
}

TEST(CityWorld, HasSpotsWhereTheTargetHidesBehindBuildings) {
  std::vector<SpotStats> stats;
  const auto spots = hiddenSpots(&stats);
  for (std::size_t i = 0; i < spots.size(); ++i)
    std::printf("hidden spot %s: %.0f%% of viewpoints occluded, best psi %.2f m\n",
                spots[i].asString().c_str(), 100 * stats[i].hidden_fraction, stats[i].best_psi);
  EXPECT_GE(spots.size(), 3u);
}

cv::Point pixel(const GridGeometry& g, double x, double y, int scale) {
  return {static_cast<int>((x - g.min.x) / g.resolution * scale),
          static_cast<int>((g.max().y - y) / g.resolution * scale)};
}

// Colours of the top view (BGR).
const cv::Vec3b kBackground(235, 235, 235);
const cv::Scalar kGridLine(210, 190, 160), kRouteColour(220, 120, 30), kViaColour(60, 180, 60),
    kSpotColour(0, 140, 255);
constexpr int kScale = 3;         // [px] per grid cell
constexpr int kViaRadius = 10;    // [px]
constexpr int kSpotHalf = 12;     // [px] half side of a hidden-spot square
constexpr int kOverlayKeep = 16;  // [px] building pixels this close to an overlay are not checked

/// Height of the highest occupied cell centre of column (i, j); < 0 when the column is empty.
double columnTop(const OccupancyGrid& grid, int i, int j) {
  const auto& g = grid.geometry();
  double top = -1;
  for (int k = 0; k < g.nz; ++k)
    if (grid.occupied(i, j, k)) top = g.cellCenter(i, j, k).z;
  return top;
}

cv::Mat drawTopView(const OccupancyGrid& grid, const std::vector<mrpt::math::TPoint3D>& spots) {
  const auto& g = grid.geometry();
  cv::Mat img(g.ny * kScale, g.nx * kScale, CV_8UC3,
              cv::Scalar(kBackground[0], kBackground[1], kBackground[2]));
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const double h = columnTop(grid, i, j);
      if (h < 0) continue;
      const int shade = static_cast<int>(200 - 150 * std::min(1.0, h / 6.0));
      img(cv::Rect(i * kScale, (g.ny - 1 - j) * kScale, kScale, kScale))
          .setTo(cv::Scalar(shade, shade, shade));
    }
  for (int m = -15; m <= 15; m += 5) {  // 5 m grid lines
    cv::line(img, pixel(g, m, -15, kScale), pixel(g, m, 15, kScale), kGridLine, 1);
    cv::line(img, pixel(g, -15, m, kScale), pixel(g, 15, m, kScale), kGridLine, 1);
  }
  for (std::size_t k = 0; k + 1 < kRoute.size(); ++k)
    cv::line(img, pixel(g, kRoute[k].x, kRoute[k].y, kScale),
             pixel(g, kRoute[k + 1].x, kRoute[k + 1].y, kScale), kRouteColour, 2);
  for (const auto& v : kRoute)
    cv::circle(img, pixel(g, v.x, v.y, kScale), kViaRadius, kViaColour, 3);
  for (const auto& s : spots) {
    const cv::Point c = pixel(g, s.x, s.y, kScale);
    cv::rectangle(img, cv::Rect(c.x - kSpotHalf, c.y - kSpotHalf, 2 * kSpotHalf, 2 * kSpotHalf),
                  kSpotColour, 3);
  }
  return img;
}

double pixelDistanceToSegment(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d d = b - a;
  const double t = std::clamp((p - a).dot(d) / std::max(d.dot(d), 1e-12), 0.0, 1.0);
  return cv::norm(p - (a + t * d));
}

cv::Vec3b colour(const cv::Scalar& s) {
  return cv::Vec3b(static_cast<uchar>(s[0]), static_cast<uchar>(s[1]), static_cast<uchar>(s[2]));
}

// The PNG written to build/world/city_top.png (doc/world.md), decoded again: darker = taller
// on every building pixel away from the overlays, the background where no solid stands, the
// route in blue, green circles on its points, orange squares on the hidden spots.
TEST(CityWorld, WritesTopViewPng) {
  const auto& grid = city().visibility;
  const auto& g = grid.geometry();
  const auto spots = hiddenSpots(nullptr);
  ASSERT_FALSE(spots.empty());
  const std::string dir = std::string(CINECHASER_BINARY_DIR) + "/world";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/city_top.png";
  ASSERT_TRUE(cv::imwrite(path, drawTopView(grid, spots))) << path;
  const cv::Mat png = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty()) << path;
  ASSERT_EQ(png.cols, g.nx * kScale);
  ASSERT_EQ(png.rows, g.ny * kScale);

  // Cell columns away from every overlay: background when empty, grey when built, and a
  // taller column never lighter than a lower one.
  auto nearOverlay = [&](cv::Point2d p) {
    for (std::size_t k = 0; k + 1 < kRoute.size(); ++k)
      if (pixelDistanceToSegment(p, pixel(g, kRoute[k].x, kRoute[k].y, kScale),
                                 pixel(g, kRoute[k + 1].x, kRoute[k + 1].y, kScale)) < kOverlayKeep)
        return true;
    for (const auto& s : spots)
      if (cv::norm(p - cv::Point2d(pixel(g, s.x, s.y, kScale))) < kOverlayKeep + kSpotHalf)
        return true;
    for (int m = -15; m <= 15; m += 5)
      if (std::abs(p.x - pixel(g, m, 0, kScale).x) < 2 ||
          std::abs(p.y - pixel(g, 0, m, kScale).y) < 2)
        return true;
    return false;
  };
  std::vector<std::pair<double, int>> built;  // (height, grey value)
  std::size_t empty_checked = 0;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const cv::Point2d p(i * kScale + 1, (g.ny - 1 - j) * kScale + 1);  // the cell's middle pixel
      if (nearOverlay(p)) continue;
      const cv::Vec3b c = png.at<cv::Vec3b>(static_cast<int>(p.y), static_cast<int>(p.x));
      const double h = columnTop(grid, i, j);
      if (h < 0) {
        ASSERT_EQ(c, kBackground) << "empty cell " << i << " " << j;
        ++empty_checked;
        continue;
      }
      ASSERT_TRUE(c[0] == c[1] && c[1] == c[2])
          << "building cell " << i << " " << j << " is not grey";
      ASSERT_LT(c[0], kBackground[0]) << "building cell " << i << " " << j;
      built.push_back({h, c[0]});
    }
  EXPECT_GT(empty_checked, 10000u);
  ASSERT_GT(built.size(), 5000u);
  std::sort(built.begin(), built.end());
  for (std::size_t k = 1; k < built.size(); ++k)
    ASSERT_LE(built[k].second, built[k - 1].second)
        << "a " << built[k].first << " m column is lighter than a " << built[k - 1].first
        << " m one";
  EXPECT_LT(built.back().second, built.front().second)
      << "the tallest and the lowest solids look the same";

  // Overlays, drawn in this order: route, circles, squares (a later one may cover an earlier one).
  auto inSquare = [&](cv::Point p) {
    for (const auto& s : spots) {
      const cv::Point c = pixel(g, s.x, s.y, kScale);
      if (std::abs(p.x - c.x) <= kSpotHalf + 2 && std::abs(p.y - c.y) <= kSpotHalf + 2) return true;
    }
    return false;
  };
  for (const auto& s : spots) {
    const cv::Point c = pixel(g, s.x, s.y, kScale);
    EXPECT_EQ(png.at<cv::Vec3b>(c.y, c.x - kSpotHalf), colour(kSpotColour))
        << "hidden spot " << s.asString();
    EXPECT_EQ(png.at<cv::Vec3b>(c.y - kSpotHalf, c.x), colour(kSpotColour))
        << "hidden spot " << s.asString();
  }
  for (const auto& v : kRoute) {
    const cv::Point c = pixel(g, v.x, v.y, kScale);
    for (const cv::Point ring :
         {cv::Point(c.x, c.y - kViaRadius), cv::Point(c.x, c.y + kViaRadius)})
      if (!inSquare(ring)) {
        EXPECT_EQ(png.at<cv::Vec3b>(ring), colour(kViaColour)) << "route point " << v.asString();
      }
  }
  std::size_t route_checked = 0;
  for (std::size_t k = 0; k + 1 < kRoute.size(); ++k)
    for (const double t : {0.25, 0.5, 0.75}) {
      const cv::Point p = pixel(g, kRoute[k].x + t * (kRoute[k + 1].x - kRoute[k].x),
                                kRoute[k].y + t * (kRoute[k + 1].y - kRoute[k].y), kScale);
      if (inSquare(p)) continue;
      EXPECT_EQ(png.at<cv::Vec3b>(p), colour(kRouteColour)) << "route leg " << k << " at " << t;
      ++route_checked;
    }
  EXPECT_GE(route_checked, 8u);
}

}  // namespace
}  // namespace cinechaser

namespace cinechaser {
namespace {

// Regression: this line of sight, whose x component is a rounding error, once made the
// accelerated traversal loop forever (boundary times lost to cancellation).
TEST(CityWorld, NearlyAxisParallelLineOfSightTerminates) {
  const mrpt::math::TPoint3D a{0.50000000000000011, 4.7000000000000002, 1},
      b{0.5, 2.2000000000000002, 0.3};
  EXPECT_EQ(visibility(city().phi_visibility, a, b),
            visibilityReference(city().phi_visibility, a, b));
}

}  // namespace
}  // namespace cinechaser
