#include <cinechaser/report/Figures.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdlib>

#include "IoTestUtil.h"

namespace cinechaser {
namespace {

constexpr int kColourTol = 2;  // [0-255] per channel

/// 20 x 12 m at 0.2 m, 4 m high: a floor slab (z in [0, 0.2)), a 3 m tower at x in [6, 8],
/// y in [4, 6] and a 1 m wall at x in [12, 13], y in [2, 8].
OccupancyGrid testWorld() {
  GridGeometry g;
  g.min = {0, 0, 0};
  g.resolution = 0.2;
  g.nx = 100;
  g.ny = 60;
  g.nz = 20;
  OccupancyGrid grid(g);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) grid.setCell(i, j, 0, OccupancyGrid::kOccupied);
  auto fill = [&](double x0, double x1, double y0, double y1, double top) {
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          const auto c = g.cellCenter(i, j, k);
          if (c.x > x0 && c.x < x1 && c.y > y0 && c.y < y1 && c.z < top)
            grid.setCell(i, j, k, OccupancyGrid::kOccupied);
        }
  };
  fill(6, 8, 4, 6, 3.0);
  fill(12, 13, 2, 8, 1.0);
  return grid;
}

/// The target walks around the tower; the chaser follows 2 m behind.
RunRecord curvedRun() {
  RunRecord run;
  run.name = "curved";
  run.via_points = {{3, 2, 0}, {10, 3, 0}, {16, 9, 0}};
  for (int i = 0; i <= 300; ++i) {
    RunSample s;
    s.t = 0.1 * i;
    const double a = s.t / 30.0;
    s.target = {2 + 15 * a, 2 + 7 * a * a, 0};
    s.aim = {s.target.x, s.target.y, 0.5};
    s.chaser = {s.target.x - 2, s.target.y - 0.5 + 0.3 * std::sin(s.t), 2.0};
    s.line_of_sight_free = !(i >= 120 && i < 150);
    s.in_fov = !(i >= 200 && i < 215);
    s.psi = s.line_of_sight_free ? 0.6 + 0.2 * std::sin(0.3 * s.t) : 0;
    s.phi_target = 0.8 + 0.3 * std::cos(0.2 * s.t);
    s.phi_chaser = 1.5;
    run.samples.push_back(s);
  }
  return run;
}

void maybeKeep(const std::string& name, const cv::Mat& img) {
  if (const char* dir = std::getenv("CINECHASER_FIGURE_DIR"))
    writePng(std::string(dir) + "/" + name, img);
}

bool near(const cv::Vec3b& a, const cv::Vec3b& b) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(int(a[c]) - int(b[c])) > kColourTol) return false;
  return true;
}

TEST(Figures, TopDownColoursObstaclesByHeightAndSkipsTheFloor) {
  const OccupancyGrid grid = testWorld();
  const RunRecord run = curvedRun();
  FigureOptions opt;
  const Figure fig = renderTopDownFigure(run, &grid, opt, "curved run");
  maybeKeep("topdown.png", fig.image);
  ASSERT_EQ(fig.frames.size(), 1u);
  const PlotFrame& f = fig.frames[0];
  // Shown: the union of the grid (0..20 x 0..12) and the paths plus 1 m (the chaser starts
  // at x = 0), at 25 px/m.
  EXPECT_DOUBLE_EQ(f.x_min, -1);
  EXPECT_DOUBLE_EQ(f.x_max, 20);
  EXPECT_DOUBLE_EQ(f.y_min, 0);
  EXPECT_DOUBLE_EQ(f.y_max, 12);
  EXPECT_NEAR(f.area.width, 21 * opt.pixels_per_metre, 1);
  EXPECT_NEAR(f.area.height, 12 * opt.pixels_per_metre, 1);
  auto at = [&](double x, double y) {
    const cv::Point2d p = f.toPixel(x, y);
    return fig.image.at<cv::Vec3b>(static_cast<int>(p.y), static_cast<int>(p.x));
  };
  const cv::Vec3b white(255, 255, 255);
  const cv::Vec3b tower = at(7, 5.2), wall = at(12.5, 7.5), floor = at(18, 1);
  EXPECT_TRUE(near(floor, white)) << floor;  // the floor layer is not an obstacle
  EXPECT_FALSE(near(tower, white)) << tower;
  EXPECT_FALSE(near(wall, white)) << wall;
  EXPECT_FALSE(near(tower, wall)) << "different heights, different colours";
  // Same column height, same colour; viridis runs dark (low) to bright (high).
  EXPECT_TRUE(near(at(6.5, 4.5), tower));
  EXPECT_GT(tower[1] + tower[2], wall[1] + wall[2]) << "the taller tower is brighter (more yellow)";

  // With floor skipping off, the floor colours every column.
  opt.skip_floor_layers = false;
  const Figure with_floor = renderTopDownFigure(run, &grid, opt, "floor kept");
  const cv::Point2d p = with_floor.frames[0].toPixel(18, 1);
  EXPECT_FALSE(near(with_floor.image.at<cv::Vec3b>(int(p.y), int(p.x)), white));
}

TEST(Figures, TopDownDrawsThePathsWhereTheyAre) {
  const RunRecord run = curvedRun();
  FigureOptions opt;
  const Figure fig = renderTopDownFigure(run, nullptr, opt, "no grid");
  const PlotFrame& f = fig.frames[0];
  // Area = the paths' bounding box plus 1 m.
  EXPECT_NEAR(f.x_min, 0 - 1, 1e-9);
  EXPECT_NEAR(f.x_max, 17 + 1, 1e-9);
  // A pixel of the target colour (red: R high, B low) near each of a few target samples.
  for (const int i : {0, 60, 200, 300}) {
    const cv::Point2d c = f.toPixel(run.samples[i].target.x, run.samples[i].target.y);
    bool found = false;
    for (int dv = -3; dv <= 3 && !found; ++dv)
      for (int du = -3; du <= 3 && !found; ++du) {
        const auto v = fig.image.at<cv::Vec3b>(int(c.y) + dv, int(c.x) + du);
        found = v[2] > 180 && v[0] < 100 && v[1] < 100;
      }
    EXPECT_TRUE(found) << "sample " << i;
  }
  RunRecord empty;
  EXPECT_THROW(renderTopDownFigure(empty, nullptr, opt, "x"), std::invalid_argument);
}

TEST(Figures, TimePlotsMapSeriesIntoTheirPanels) {
  const RunRecord run = curvedRun();
  FigureOptions opt;
  opt.desired_distance_m = 2.5;
  const Figure fig = renderTimePlots(run, opt, "time plots");
  maybeKeep("timeplots.png", fig.image);
  // phi(x_p), psi, distance, framing error, view rate.
  ASSERT_EQ(fig.frames.size(), 5u);
  EXPECT_EQ(fig.image.cols, opt.plot_width_px);
  for (std::size_t p = 0; p < fig.frames.size(); ++p) {
    EXPECT_DOUBLE_EQ(fig.frames[p].x_min, 0);
    EXPECT_DOUBLE_EQ(fig.frames[p].x_max, 30);
    if (p > 0) {
      EXPECT_GT(fig.frames[p].area.y, fig.frames[p - 1].area.y + fig.frames[p - 1].area.height);
    }
  }
  // Every phi(x_p) and distance sample lies inside its panel's range.
  for (const auto& s : run.samples) {
    EXPECT_LE(s.phi_target, fig.frames[0].y_max);
    EXPECT_GE(s.phi_target, fig.frames[0].y_min);
    EXPECT_LE((s.chaser - s.aim).norm(), fig.frames[2].y_max);
    EXPECT_LE(s.framing_error * 180 / M_PI, fig.frames[3].y_max);
    EXPECT_GE(s.framing_error * 180 / M_PI, fig.frames[3].y_min);
  }
  EXPECT_GE(fig.frames[2].y_max, 2.5);
  // The psi curve is drawn where the frame says: its colour at sample 50.
  const auto& s = run.samples[50];
  const cv::Point2d c = fig.frames[1].toPixel(s.t, s.psi);
  bool found = false;
  for (int dv = -2; dv <= 2 && !found; ++dv) {
    const auto v = fig.image.at<cv::Vec3b>(int(std::lround(c.y)) + dv, int(std::lround(c.x)));
    found = v[0] > 100 && v[2] < 60;  // dark blue
  }
  EXPECT_TRUE(found);
  // Occlusion (samples 120..149) is shaded: light red at mid-height of the psi panel.
  const cv::Point2d o =
      fig.frames[1].toPixel(13.5, 0.5 * (fig.frames[1].y_min + fig.frames[1].y_max));
  const auto shade = fig.image.at<cv::Vec3b>(int(o.y), int(o.x));
  EXPECT_TRUE(shade[2] > 240 && shade[0] < 215) << shade;
  EXPECT_THROW(renderTimePlots(RunRecord{}, opt, "x"), std::invalid_argument);
}

TEST(Figures, PngRoundTripIsLossless) {
  const Figure fig = renderTimePlots(curvedRun(), FigureOptions{}, "png");
  testing::TempDir d;
  writePng(d.file("f.png"), fig.image);
  const cv::Mat back = cv::imread(d.file("f.png"), cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), fig.image.size());
  EXPECT_EQ(cv::norm(back, fig.image, cv::NORM_INF), 0);
  EXPECT_EQ(d.list(), std::vector<std::string>{"f.png"});
  EXPECT_THROW(writePng(d.file("e.png"), cv::Mat()), std::invalid_argument);
}

TEST(Figures, OptionsValidate) {
  FigureOptions o;
  EXPECT_NO_THROW(o.validate("figures"));
  o.pixels_per_metre = 0;
  EXPECT_THROW(o.validate("figures"), ConfigError);
  o = FigureOptions{};
  o.floor_layer_fraction = 1.5;
  EXPECT_THROW(o.validate("figures"), ConfigError);
}

}  // namespace
}  // namespace cinechaser
