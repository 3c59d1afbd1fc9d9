// The known-space figure of an online map: on a synthetic grid (colours checked cell by cell)
// and on the map built from Debian's real RGB-D frame (build/mapping/tests_rgbd_map.png,
// doc/mapping.md).
#include <cinechaser/report/Figures.h>
#include <cinechaser/world/DepthRawlogMap.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

namespace cinechaser {
namespace {

TEST(KnownSpaceFigure, ColoursFreeOccupiedAndUnknownCells) {
  // 20 x 10 cells of 0.1 m: x < 0.5 m free, 0.5..1 m occupied, beyond unknown.
  OccupancyGrid grid(GridGeometry::covering({0, 0, 0}, {2, 1, 0.3}, 0.1), OccupancyGrid::kUnknown);
  const GridGeometry& g = grid.geometry();
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < 10; ++i)
        grid.setCell(i, j, k, i < 5 ? OccupancyGrid::kFree : OccupancyGrid::kOccupied);
  FigureOptions opt;
  opt.pixels_per_metre = 100;
  const Figure fig = renderKnownSpaceFigure(grid, 0.15, nullptr, opt, "synthetic");
  ASSERT_EQ(fig.frames.size(), 1u);
  const PlotFrame& f = fig.frames[0];
  const auto colourAt = [&](double x, double y) {
    const cv::Point2d p = f.toPixel(x, y);
    return fig.image.at<cv::Vec3b>(static_cast<int>(p.y), static_cast<int>(p.x));
  };
  EXPECT_EQ(colourAt(0.25, 0.5), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(colourAt(0.75, 0.5), cv::Vec3b(50, 50, 50));
  EXPECT_EQ(colourAt(1.5, 0.5), cv::Vec3b(185, 185, 185));
  EXPECT_THROW(renderKnownSpaceFigure(grid, 5.0, nullptr, opt, "z outside"), std::invalid_argument);
}

TEST(KnownSpaceFigure, MapOfTheRealRgbdFrameIsWrittenAsPng) {
  const std::string rawlog = "/usr/share/mrpt/datasets/tests_rgbd.rawlog";
  if (!std::filesystem::exists(rawlog)) GTEST_SKIP() << rawlog << " missing (package mrpt-common)";
  const DepthRawlogMap m = mapFromDepthRawlog(rawlog, {});
  const double z = m.scans.front().origin.z;
  FigureOptions opt;
  opt.pixels_per_metre = 120;
  const Figure fig = renderKnownSpaceFigure(m.map->knownGrid(), z, nullptr, opt,
                                            "tests_rgbd.rawlog: online map at the camera's height");
  const std::string dir = std::string(CINECHASER_BINARY_DIR) + "/mapping";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/tests_rgbd_map.png";
  writePng(path, fig.image);
  const cv::Mat png = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty()) << path;
  // The slice shows all three states.
  std::size_t n[3] = {0, 0, 0};
  const cv::Rect a = fig.frames[0].area;
  for (int r = a.y; r < a.y + a.height; ++r)
    for (int c = a.x; c < a.x + a.width; ++c) {
      const cv::Vec3b v = png.at<cv::Vec3b>(r, c);
      n[0] += v == cv::Vec3b(255, 255, 255);
      n[1] += v == cv::Vec3b(50, 50, 50);
      n[2] += v == cv::Vec3b(185, 185, 185);
    }
  EXPECT_GT(n[0], 1000u);
  EXPECT_GT(n[1], 100u);
  EXPECT_GT(n[2], 1000u);
}

}  // namespace
}  // namespace cinechaser
