#include <cinechaser/report/Footage.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>

#include "ErrorMessages.h"
#include "IoTestUtil.h"
#include "SyntheticRun.h"
#include "TestWorlds.h"

namespace cinechaser {
namespace {

using testing_worlds::Block;

// The last sample at or before each frame's time, found by brute force.
std::size_t lastSampleAtOrBefore(const RunRecord& run, double t) {
  std::size_t best = 0;
  for (std::size_t i = 0; i < run.samples.size(); ++i)
    if (run.samples[i].t <= t + 1e-9) best = i;
  return best;
}

TEST(Footage, FrameCountIsDurationTimesFps) {
  const RunRecord run = testing::syntheticRun(121);  // 0 .. 12.0 s at 10 Hz
  for (const double fps : {10.0, 5.0, 25.0, 4.0}) {
    const auto frames = videoFrameSamples(run, fps);
    EXPECT_EQ(frames.size(), static_cast<std::size_t>(std::lround(12.0 * fps))) << fps;
    for (std::size_t k = 0; k < frames.size(); ++k)
      EXPECT_EQ(frames[k], lastSampleAtOrBefore(run, k / fps)) << "fps " << fps << " frame " << k;
  }
  RunRecord shifted = run;  // times need not start at 0
  for (auto& s : shifted.samples) s.t += 3.3;
  EXPECT_EQ(videoFrameSamples(shifted, 10).size(), 120u);
  EXPECT_TRUE(videoFrameSamples(RunRecord{}, 10).empty());
  EXPECT_THROW(videoFrameSamples(run, 0), std::invalid_argument);
}

TEST(Footage, OptionsAreValidatedAndNamed) {
  OutputOptions o;
  EXPECT_NO_THROW(o.validate("output"));
  EXPECT_EQ(o.video, VideoMode::kOff);  // off unless asked for
  EXPECT_FALSE(o.scene3d);
  mrpt::config::CConfigFileMemory cfg;
  cfg.write("output", "video", "sidebyside");
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(
      [&] { loadOptionsStrict(o, cfg, "output"); },
      {"[output] video = sidebyside", "off | onboard | side_by_side"}));
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, std::string>>{{"video_width", "321"},
                                                        {"video_height", "0"},
                                                        {"video_fps", "0"},
                                                        {"contact_sheet_period_s", "-1"},
                                                        {"framing_guide", "golden"},
                                                        {"renderer", "opengl"},
                                                        {"render_threads", "-1"}}) {
    mrpt::config::CConfigFileMemory c;
    c.write("output", key, value);
    OutputOptions x;
    EXPECT_THROW(loadOptionsStrict(x, c, "output"), ConfigError) << key;
  }
  mrpt::config::CConfigFileMemory good;
  good.write("output", "video", "side_by_side");
  good.write("output", "scene3d", "true");
  good.write("output", "video_fps", "12.5");
  EXPECT_EQ(o.renderer, OnboardRenderer::kRaster);  // the default
  good.write("output", "renderer", "sphere_trace");
  loadOptionsStrict(o, good, "output");
  EXPECT_EQ(o.renderer, OnboardRenderer::kSphereTrace);
  EXPECT_EQ(o.video, VideoMode::kSideBySide);
  EXPECT_TRUE(o.scene3d);
  EXPECT_EQ(o.video_fps, 12.5);
}

// The synthetic run (target along +x, drone 2 m behind) in a small world with a floor.
struct SmallWorld {
  testing_worlds::World w = testing_worlds::makeWorld({-4, -3, 0}, {6, 3, 3}, 0.1,
                                                      {Block{{1.5, 1.0, 0}, {2.5, 2.0, 2.0}}});
};

FootageInput footageInput(const SmallWorld& sw, const RunRecord& run) {
  FootageInput in;
  in.run = &run;
  in.world = {&sw.w.collision, groundHeight(sw.w.collision_grid)};
  in.voxels = &sw.w.collision_grid;
  in.grid = &sw.w.collision_grid;
  return in;
}

TEST(Footage, WritesTheVideoTheContactSheetAndNoTemporaries) {
  const SmallWorld sw;
  const RunRecord run = testing::syntheticRun(41);  // 4.0 s
  for (const auto& [mode, renderer] : std::vector<std::pair<VideoMode, OnboardRenderer>>{
           {VideoMode::kOnboard, OnboardRenderer::kRaster},
           {VideoMode::kSideBySide, OnboardRenderer::kRaster},
           {VideoMode::kOnboard, OnboardRenderer::kSphereTrace}}) {
    testing::TempDir d;
    OutputOptions o;
    o.video = mode;
    o.renderer = renderer;
    o.video_width = 160;
    o.video_height = 120;
    o.video_fps = 10;
    o.contact_sheet_period_s = 1.0;
    std::vector<double> progress;
    const auto written =
        writeFootage(d.file(""), footageInput(sw, run), o, [&](double t, double total) {
          EXPECT_EQ(total, 4.0);
          progress.push_back(t);
        });
    ASSERT_EQ(written.size(), 2u);
    const std::string video =
        d.file(mode == VideoMode::kOnboard ? kOnboardVideoFile : kSideBySideVideoFile);
    EXPECT_EQ(written[0], video);
    EXPECT_EQ(progress.size(), 41u);  // one call a frame, then the end
    EXPECT_EQ(progress.back(), 4.0);
    cv::VideoCapture cap(video, cv::CAP_OPENCV_MJPEG);
    ASSERT_TRUE(cap.isOpened()) << video;
    int frames = 0;
    cv::Mat f;
    while (cap.read(f)) {
      ++frames;
      EXPECT_EQ(f.rows, 120);
      if (mode == VideoMode::kOnboard)
        EXPECT_EQ(f.cols, 160);
      else
        EXPECT_GT(f.cols, 160);
    }
    EXPECT_EQ(frames, 40);  // duration x fps
    const cv::Mat sheet = cv::imread(d.file(kContactSheetFile));
    ASSERT_FALSE(sheet.empty());
    // Frames at 0, 1, 2, 3 s: one row of four 160 x 120 tiles with 4 px gaps.
    EXPECT_EQ(sheet.cols, 4 * 160 + 5 * 4);
    EXPECT_EQ(sheet.rows, 120 + 2 * 4);
    for (const auto& e : std::filesystem::directory_iterator(d.file("")))
      EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

// The video's frames (rendered in YCbCr planes and handed to libjpeg as raw 4:2:0 data) against
// the same frames rendered in BGR and encoded by cv::imencode at the video's quality: over 40 dB
// apart, and as close to the uncompressed BGR frame as imencode's. On sizes that are no multiple
// of a JPEG block or macroblock too (the planes are padded as libjpeg pads an image), and on
// the side-by-side frames (against the BGR sideBySideFrame).
TEST(Footage, VideoFramesMatchTheBgrFramesEncodedByOpenCv) {
  const SmallWorld sw;
  const RunRecord run = testing::syntheticRun(11);  // 1.0 s: 10 frames
  for (const auto& [mode, size] :
       std::vector<std::pair<VideoMode, cv::Size>>{{VideoMode::kOnboard, {160, 120}},
                                                   {VideoMode::kOnboard, {50, 38}},
                                                   {VideoMode::kSideBySide, {96, 72}}}) {
    testing::TempDir d;
    OutputOptions o;
    o.video = mode;
    o.video_width = size.width;
    o.video_height = size.height;
    const FootageInput in = footageInput(sw, run);
    writeFootage(d.file(""), in, o);
    const bool side = mode == VideoMode::kSideBySide;
    cv::VideoCapture cap(d.file(side ? kSideBySideVideoFile : kOnboardVideoFile),
                         cv::CAP_OPENCV_MJPEG);
    ASSERT_TRUE(cap.isOpened());
    const VoxelMesh mesh = meshOccupiedVoxels(*in.voxels);
    OnboardWorld world = in.world;
    world.mesh = &mesh;
    OnboardViewOptions view;
    view.width = size.width;
    view.height = size.height;
    view.threads = 1;
    const Figure topdown = renderTopDownFigure(run, in.grid, in.figures, run.name);
    const std::vector<std::size_t> frames = videoFrameSamples(run, o.video_fps);
    ASSERT_EQ(frames.size(), 10u);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const RunSample& s = run.samples[frames[k]];
      const cv::Mat onboard = renderOnboardView(world, s, cameraPoseAt(s), in.camera, view).image;
      const cv::Mat bgr = side ? sideBySideFrame(onboard, topdown, s, in.camera) : onboard;
      std::vector<std::uint8_t> jpeg;
      ASSERT_TRUE(cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}));
      const cv::Mat reference = cv::imdecode(jpeg, cv::IMREAD_COLOR);
      cv::Mat decoded;
      ASSERT_TRUE(cap.read(decoded)) << k;
      ASSERT_EQ(decoded.size(), bgr.size()) << k;
      EXPECT_GT(cv::PSNR(decoded, reference), 40) << "frame " << k << " " << size;
      EXPECT_GT(cv::PSNR(decoded, bgr), cv::PSNR(reference, bgr) - 0.5)
          << "frame " << k << " " << size;
    }
    cv::Mat beyond;
    EXPECT_FALSE(cap.read(beyond));
  }
}

TEST(Footage, TheRasterRendererNeedsTheVoxels) {
  const SmallWorld sw;
  const RunRecord run = testing::syntheticRun(11);
  testing::TempDir d;
  FootageInput in = footageInput(sw, run);
  in.voxels = nullptr;
  OutputOptions o;
  o.video = VideoMode::kOnboard;
  try {
    writeFootage(d.file(""), in, o);
    FAIL() << "rendered without voxels";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("voxel"), std::string::npos) << e.what();
  }
  const VoxelMesh mesh = meshOccupiedVoxels(sw.w.collision_grid);
  in.world.mesh = &mesh;  // a mesh given replaces the grid
  EXPECT_EQ(writeFootage(d.file(""), in, o).size(), 2u);
}

TEST(Footage, OffWritesNothing) {
  const SmallWorld sw;
  const RunRecord run = testing::syntheticRun(11);
  testing::TempDir d;
  EXPECT_TRUE(writeFootage(d.file(""), footageInput(sw, run), OutputOptions{}).empty());
  EXPECT_TRUE(std::filesystem::is_empty(d.file("")));
}

TEST(Footage, SideBySideDrawsTheDroneAndTargetOnTheTopDownView) {
  const SmallWorld sw;
  const RunRecord run = testing::syntheticRun(21);
  const Figure top = renderTopDownFigure(run, &sw.w.collision_grid, FigureOptions{}, "t");
  const cv::Mat onboard(120, 160, CV_8UC3, cv::Scalar(0, 0, 0));
  const RunSample& s = run.samples[10];
  const cv::Mat frame = sideBySideFrame(onboard, top, s, CameraOptions{});
  ASSERT_EQ(frame.rows, 120);
  const double scale = 120.0 / top.image.rows;
  EXPECT_EQ(frame.cols, 160 + static_cast<int>(std::lround(top.image.cols * scale)) +
                            static_cast<int>(std::lround(top.image.cols * scale)) % 2);
  // The drone's dot (dark blue) and the target's (red) at their scaled positions.
  const auto at = [&](const mrpt::math::TPoint3D& p) {
    const cv::Point2d q = top.frames.front().toPixel(p.x, p.y) * scale;
    return frame.at<cv::Vec3b>(static_cast<int>(std::lround(q.y)),
                               160 + static_cast<int>(std::lround(q.x)));
  };
  EXPECT_EQ(at(s.chaser), cv::Vec3b(150, 60, 0));
  EXPECT_EQ(at(s.target), cv::Vec3b(40, 40, 215));
  // The left part is the onboard image, untouched.
  EXPECT_EQ(cv::countNonZero(frame(cv::Rect(0, 0, 160, 120)).reshape(1)), 0);
}

}  // namespace
}  // namespace cinechaser
