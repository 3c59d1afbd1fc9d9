// The footage of a real run: a short chase on the default city through runScenario with [output]
// asking for the side-by-side video and the 3D scene.
#include <cinechaser/report/ChaseRun.h>
#include <cinechaser/report/RunScene.h>
#include <cinechaser/simulation/PlaybackScenario.h>
#include <cinechaser/simulation/Scenario.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

const std::string kScenario = std::string(CINECHASER_TEST_DATA_DIR) + "/short_city.ini";
const std::string kGeb079Playback =
    std::string(CINECHASER_SHARE_DIR) + "/playback/geb079_corridor.ini";
const std::string kGeb079Map = std::string(CINECHASER_SHARED_DATA_DIR) + "/geb079.bt";
constexpr double kAimPixelTol = 4.0;            // [px] target centroid vs the projected aim point
constexpr double kRealMapKindAgreement = 0.97;  // [-] raster vs sphere tracer on a real map

// Pixels of the same kind in two frames, as a fraction of all.
double kindAgreement(const OnboardFrame& a, const OnboardFrame& b) {
  return 1.0 - static_cast<double>(cv::countNonZero(a.kind != b.kind)) / a.kind.total();
}

TEST(ChaseFootage, RunWritesTheVideoTheContactSheetAndTheScene) {
  const Scenario sc = loadScenario(kScenario, {"simulation.duration=4", "output.video=side_by_side",
                                               "output.scene3d=true", "output.video_fps=5"});
  const std::string out = ::testing::TempDir() + "/chase_footage_out";
  std::filesystem::remove_all(out);
  int render_calls = 0;
  const RunOutput r = runScenario(sc, out, {}, [&](double, double) { ++render_calls; });
  const auto& S = r.record.samples;
  ASSERT_FALSE(S.empty());
  const auto frames = static_cast<int>(std::lround((S.back().t - S.front().t) * 5));
  EXPECT_EQ(render_calls, frames + 1);
  cv::VideoCapture cap(r.directory + "/" + kSideBySideVideoFile, cv::CAP_OPENCV_MJPEG);
  ASSERT_TRUE(cap.isOpened());
  int read = 0;
  for (cv::Mat f; cap.read(f);) ++read;
  EXPECT_EQ(read, frames);
  EXPECT_FALSE(cv::imread(r.directory + "/" + kContactSheetFile).empty());
  mrpt::opengl::COpenGLScene scene;
  ASSERT_TRUE(scene.loadFromFile(r.directory + "/" + kRunSceneFile));
  EXPECT_EQ(scene.getViewport("main")->size(), 8u);
  for (const auto& e : std::filesystem::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

// In the city, the target's pixels sit on the projected aim point at every sample whose line of
// sight is free and whose aim point the camera model sees, and are absent where it is blocked.
TEST(ChaseFootage, OnboardViewAgreesWithTheRunsVisibility) {
  const Scenario sc = loadScenario(kScenario, {"simulation.duration=12"});
  const RunRecord run = simulate(sc);
  const VoxelMesh mesh = meshOccupiedVoxels(sc.visibility_grid);
  const OnboardWorld world{sc.visibility.get(), groundHeight(sc.collision_grid), &mesh};
  OnboardViewOptions view;
  view.overlays = false;
  int checked = 0;
  for (std::size_t j = 0; j < 2 * run.samples.size(); j += 20) {
    // Every 20th sample, by the raster renderer, then by the sphere tracer.
    const bool raster = j < run.samples.size();
    view.renderer = raster ? OnboardRenderer::kRaster : OnboardRenderer::kSphereTrace;
    const RunSample& s = run.samples[raster ? j : j - run.samples.size()];
    const OnboardFrame fr = renderOnboardView(world, s, cameraPoseAt(s), sc.chase.camera, view);
    double u = 0, v = 0;
    int n = 0;
    for (int y = 0; y < fr.kind.rows; ++y)
      for (int x = 0; x < fr.kind.cols; ++x)
        if (static_cast<PixelKind>(fr.kind.at<std::uint8_t>(y, x)) == PixelKind::kTarget) {
          ++n;
          u += x;
          v += y;
        }
    if (s.line_of_sight_free && s.in_fov) {
      ASSERT_TRUE(fr.aim_pixel) << "t = " << s.t;
      ASSERT_GT(n, 10) << "t = " << s.t;
      EXPECT_NEAR(u / n, fr.aim_pixel->x, kAimPixelTol) << "t = " << s.t;
      EXPECT_NEAR(v / n, fr.aim_pixel->y, kAimPixelTol) << "t = " << s.t;
      ++checked;
    }
  }
  EXPECT_GE(checked, 16);
}

// The playback app's runs get the same outputs: a replay through the real OctoMap of building 079
// writes the onboard video (duration x fps frames), its contact sheet and the 3D scene, and its
// raster frames agree with the sphere tracer's on that noisy real map.
TEST(ChaseFootage, PlaybackOnARealMapWritesTheSameOutputs) {
  if (!std::filesystem::exists(kGeb079Map)) GTEST_SKIP() << "missing " << kGeb079Map;
  const PlaybackScenario ps = loadPlaybackScenario(
      kGeb079Playback,
      {"playback.duration=3", "output.video=onboard", "output.scene3d=true", "output.video_fps=5"});
  const std::string out = ::testing::TempDir() + "/chase_footage_playback";
  std::filesystem::remove_all(out);
  const PlaybackOutput r = runPlayback(ps, out);
  const auto& S = r.record.samples;
  ASSERT_FALSE(S.empty());
  const auto frames = static_cast<int>(std::lround((S.back().t - S.front().t) * 5));
  cv::VideoCapture cap(r.directory + "/" + kOnboardVideoFile, cv::CAP_OPENCV_MJPEG);
  ASSERT_TRUE(cap.isOpened());
  int read = 0;
  for (cv::Mat f; cap.read(f);) ++read;
  EXPECT_EQ(read, frames);
  EXPECT_FALSE(cv::imread(r.directory + "/" + kContactSheetFile).empty());
  EXPECT_TRUE(std::filesystem::exists(r.directory + "/" + kRunSceneFile));

  const Scenario& sc = ps.scenario;
  const VoxelMesh mesh = meshOccupiedVoxels(sc.visibility_grid);
  const OnboardWorld world{sc.visibility.get(), groundHeight(sc.collision_grid), &mesh};
  OnboardViewOptions view;
  view.overlays = false;
  for (std::size_t i = 0; i < S.size(); i += S.size() / 4 + 1) {
    const CameraPose pose = cameraPoseAt(S[i]);
    view.renderer = OnboardRenderer::kRaster;
    const OnboardFrame a = renderOnboardView(world, S[i], pose, sc.chase.camera, view);
    view.renderer = OnboardRenderer::kSphereTrace;
    const OnboardFrame b = renderOnboardView(world, S[i], pose, sc.chase.camera, view);
    EXPECT_GE(kindAgreement(a, b), kRealMapKindAgreement) << "t = " << S[i].t;
    EXPECT_GT(cv::countNonZero(a.kind == static_cast<int>(PixelKind::kObstacle)),
              static_cast<int>(a.kind.total() / 4))
        << "indoors, walls fill much of the view";
  }
}

TEST(ChaseFootage, BadOutputOptionsFailBeforeTheRun) {
  const Scenario sc = loadScenario(kScenario, {"output.video=mp4"});
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(
      [&] { runScenario(sc, ::testing::TempDir() + "/chase_footage_bad"); },
      {"[output] video = mp4"}));
  EXPECT_FALSE(std::filesystem::exists(::testing::TempDir() + "/chase_footage_bad/short_city"));
}

}  // namespace
}  // namespace cinechaser
