#include <cinechaser/report/OnboardView.h>
#include <cinechaser/world/Visibility.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "TestWorlds.h"

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;
using testing_worlds::Block;
using testing_worlds::makeWorld;

constexpr double kRes = 0.1;          // [m] voxel size of the test worlds
constexpr double kDepthTol = 0.02;    // [m] surfaces are found to within a bisected step
constexpr double kAimPixelTol = 3.0;  // [px] target centroid vs the projected aim point
constexpr double kRoundTripTol = 1e-6;
constexpr double kRendererKindAgreement = 0.98;  // [-] pixels of the same kind in both renderers
constexpr double kRendererDepthP99Tol = 0.05;    // [m] 99th percentile of their depth difference
constexpr double kColourRoundingTol = 2;         // [levels] of a colour channel, float rounding
constexpr int kMaxRoundingKindChanges = 3;       // [px] pixels on a silhouette that may flip
constexpr double kCapsuleDepthTol = 1e-3;        // [m] the capsule's depth, solved exactly by both
constexpr double kYCbCrRoundTripTol = 3;  // [levels] BGR -> 8-bit YCbCr -> BGR, OpenCV's rounding

// A 20 m x 10 m x 6 m world with a floor one cell thick (top at z = 0.1) and a wall
// x in [8, 9], spanning the whole width and height.
const testing_worlds::World& wallWorld() {
  static const testing_worlds::World w =
      makeWorld({-5, -5, 0}, {15, 5, 6}, kRes, {Block{{8.0, -5, 0}, {9.0, 5, 6}}});
  return w;
}

CameraOptions camera90x60(double pitch_deg) {
  CameraOptions c;
  c.hfov = 90 * M_PI / 180;
  c.vfov = 60 * M_PI / 180;
  c.pitch_down = pitch_deg * M_PI / 180;
  return c;
}

RunSample sampleAt(const TPoint3D& chaser, double yaw, const TPoint3D& target) {
  RunSample s;
  s.t = 3.25;
  s.chaser = chaser;
  s.yaw = yaw;
  s.target = target;
  s.aim = target;
  s.line_of_sight_free = true;
  return s;
}

/// `s` as the simulator records it under a fixed camera: pitched by the mount.
RunSample mounted(RunSample s, const CameraOptions& camera) {
  s.pitch = camera.pitch_down;
  return s;
}

// A field and its grid's voxel mesh: what either renderer draws from.
struct RenderWorld {
  VoxelMesh mesh;
  OnboardWorld world;
  RenderWorld(const Esdf& field, const OccupancyGrid& grid, double ground_z)
      : mesh(meshOccupiedVoxels(grid)), world{&field, ground_z, &mesh} {}
  RenderWorld(const RenderWorld&) = delete;
  RenderWorld& operator=(const RenderWorld&) = delete;
};

// Every test runs with both renderers: the same voxels, drawn two independent ways.
class OnboardViewTest : public ::testing::TestWithParam<OnboardRenderer> {
 protected:
  OnboardViewOptions plainView(int w, int h) const {
    OnboardViewOptions o;
    o.width = w;
    o.height = h;
    o.overlays = false;
    o.renderer = GetParam();
    return o;
  }
};

// Hand-computed: a level camera at (0, 0, 2) looking along +x. The ray of pixel (u, v) is
// (1, -x, y) with x = (2 (u + 0.5) / W - 1) tan 45, y = (1 - 2 (v + 0.5) / H) tan 30; it meets the
// wall face x = 8 at range 8 |(1, -x, y)|, the floor top z = 0.1 at range 1.9 |(1, -x, y)| / -y.
// Both with the floor in the field (collision) and without it (visibility: the ground plane).
TEST_P(OnboardViewTest, DepthMatchesHandComputedRangesOnALevelCamera) {
  const auto& w = wallWorld();
  for (const bool floor : {true, false}) {
    const RenderWorld rw(floor ? w.collision : w.visibility,
                         floor ? w.collision_grid : w.visibility_grid,
                         groundHeight(w.collision_grid));
    const OnboardWorld& world = rw.world;
    EXPECT_NEAR(world.ground_z, 0.1, 1e-12);
    const int W = 320, H = 240;
    const RunSample s = sampleAt({0, 0, 2}, 0, {-3, 0, 0.4});  // target behind the camera
    const OnboardFrame fr = renderOnboardView(world, s, cameraPoseAt(mounted(s, camera90x60(0))),
                                              camera90x60(0), plainView(W, H));
    ASSERT_EQ(fr.depth.rows, H);
    ASSERT_EQ(fr.depth.cols, W);
    const auto ray = [&](int u, int v) {
      const double x = 2.0 * (u + 0.5) / W - 1, y = (1 - 2.0 * (v + 0.5) / H) * std::tan(M_PI / 6);
      return std::array<double, 3>{x, y, std::sqrt(1 + x * x + y * y)};
    };
    int checked = 0;
    for (const auto& [u, v] : std::vector<std::pair<int, int>>{
             {160, 120}, {70, 60}, {250, 100}, {100, 40}, {240, 130}, {160, 200}, {5, 235}}) {
      const auto [x, y, len] = ray(u, v);
      const double wall = 8 * len;
      const double floor_range = y < 0 ? 1.9 * len / -y : INFINITY;
      const double expected = std::min(wall, floor_range);
      const auto kind = static_cast<PixelKind>(fr.kind.at<std::uint8_t>(v, u));
      EXPECT_EQ(kind, floor_range < wall ? PixelKind::kGround : PixelKind::kObstacle)
          << u << "," << v;
      EXPECT_NEAR(fr.depth.at<float>(v, u), expected, kDepthTol) << u << "," << v;
      ++checked;
    }
    EXPECT_EQ(checked, 7);
    EXPECT_FALSE(fr.aim_pixel.has_value());  // behind the camera
  }
}

// A camera pitched 30 degrees down at (0, 0, 2) on an odd-sized image: its centre pixel's ray is
// the optical axis, which meets the floor top at range 1.9 / sin 30 = 3.8 m, whatever the yaw.
TEST_P(OnboardViewTest, DepthMatchesHandComputedRangesOnAPitchedCamera) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.visibility, w.visibility_grid, groundHeight(w.collision_grid));
  const OnboardWorld& world = rw.world;
  const int W = 321, H = 241;
  const CameraOptions cam = camera90x60(30);
  for (const double yaw : {0.0, M_PI, 0.5 * M_PI}) {
    const RunSample s = sampleAt({0, 0, 2}, yaw, {0, 0, 30});  // target far above
    const OnboardFrame fr =
        renderOnboardView(world, s, cameraPoseAt(mounted(s, cam)), cam, plainView(W, H));
    EXPECT_NEAR(fr.depth.at<float>(120, 160), 3.8, kDepthTol) << "yaw " << yaw;
    EXPECT_EQ(static_cast<PixelKind>(fr.kind.at<std::uint8_t>(120, 160)), PixelKind::kGround);
    // The top row looks 0.1 degrees below the horizon: the ground it meets lies beyond max_range.
    if (yaw == M_PI) {
      EXPECT_EQ(static_cast<PixelKind>(fr.kind.at<std::uint8_t>(0, 160)), PixelKind::kSky);
      EXPECT_TRUE(std::isinf(fr.depth.at<float>(0, 160)));
    }
  }
}

TEST(OnboardView, ProjectionInvertsThePixelRays) {
  const CameraOptions cam = camera90x60(13);
  const CameraPose pose{{1, -2, 3}, 0.7, cam.pitch_down};
  for (const auto& [u, v] : std::vector<std::pair<double, double>>{
           {0, 0}, {319, 239}, {100.25, 50.5}, {160, 120}, {-20, 300}}) {
    const TPoint3D d = pixelRay(pose, cam, 320, 240, u, v);
    EXPECT_NEAR(d.norm(), 1, 1e-12);
    for (const double range : {0.5, 7.0, 40.0}) {
      const auto p = projectToPixel(pose, cam, 320, 240, pose.position + d * range);
      ASSERT_TRUE(p.has_value());
      EXPECT_NEAR(p->x, u, kRoundTripTol);
      EXPECT_NEAR(p->y, v, kRoundTripTol);
    }
  }
  EXPECT_FALSE(
      projectToPixel(pose, cam, 320, 240, pose.position - pixelRay(pose, cam, 320, 240, 160, 120)));
}

struct TargetPixels {
  int count = 0;
  double u = 0, v = 0;  // centroid
};

TargetPixels targetPixels(const OnboardFrame& fr) {
  TargetPixels t;
  for (int v = 0; v < fr.kind.rows; ++v)
    for (int u = 0; u < fr.kind.cols; ++u)
      if (static_cast<PixelKind>(fr.kind.at<std::uint8_t>(v, u)) == PixelKind::kTarget) {
        ++t.count;
        t.u += u;
        t.v += v;
      }
  if (t.count > 0) {
    t.u /= t.count;
    t.v /= t.count;
  }
  return t;
}

// Targets at several places in front of the wall, seen from drones at several places: the
// target's pixels appear, centred on the projected aim point, exactly when the line of sight is
// free (psi > 0 in the visibility field) and the aim point is in the camera model's field of view.
TEST_P(OnboardViewTest, TargetAppearsAtTheAimPointWhenVisibleAndNotWhenOccluded) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.visibility, w.visibility_grid, groundHeight(w.collision_grid));
  const OnboardWorld& world = rw.world;
  const CameraOptions cam = camera90x60(13);
  OnboardViewOptions view = plainView(320, 240);
  view.target_radius = 0.25;
  int visible = 0, occluded = 0, outside = 0;
  for (const TPoint3D target : {TPoint3D(5, 1, 0.4), TPoint3D(6, -2, 0.4), TPoint3D(3, 3, 0.4),
                                TPoint3D(11, 0, 0.4), TPoint3D(12, -2.5, 0.4)}) {
    for (const TPoint3D chaser : {TPoint3D(0, 0, 2.5), TPoint3D(1, -3, 1.5), TPoint3D(-3, 2, 3)}) {
      for (const double yaw_offset : {0.0, 0.3, 2.5}) {
        const double yaw = std::atan2(target.y - chaser.y, target.x - chaser.x) + yaw_offset;
        RunSample s = sampleAt(chaser, yaw, target);
        s.line_of_sight_free = visibility(w.visibility, chaser, target) > 0;
        s.in_fov = inFieldOfView(cam, chaser, yaw, cam.pitch_down, target);
        const OnboardFrame fr =
            renderOnboardView(world, s, cameraPoseAt(mounted(s, cam)), cam, view);
        const TargetPixels t = targetPixels(fr);
        if (s.line_of_sight_free && s.in_fov) {
          ++visible;
          ASSERT_TRUE(fr.aim_pixel.has_value());
          EXPECT_GT(t.count, 20) << target.asString() << " from " << chaser.asString();
          EXPECT_NEAR(t.u, fr.aim_pixel->x, kAimPixelTol) << target.asString();
          EXPECT_NEAR(t.v, fr.aim_pixel->y, kAimPixelTol) << target.asString();
        } else {
          (s.line_of_sight_free ? outside : occluded) += 1;
          if (!s.line_of_sight_free) {
            EXPECT_EQ(t.count, 0) << target.asString() << " occluded";
          }
          if (!s.in_fov && !fr.aim_pixel) {
            EXPECT_EQ(t.count, 0) << target.asString() << " behind";
          }
        }
      }
    }
  }
  // Every case occurred.
  EXPECT_GE(visible, 5);
  EXPECT_GE(occluded, 6);
  EXPECT_GE(outside, 3);
}

TEST_P(OnboardViewTest, OverlaysMarkABlockedLineOfSight) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.visibility, w.visibility_grid, groundHeight(w.collision_grid));
  const OnboardWorld& world = rw.world;
  const CameraOptions cam = camera90x60(13);
  RunSample s = sampleAt({0, 0, 2}, 0, {12, 0, 0.4});
  OnboardViewOptions view = plainView(320, 240);
  view.overlays = true;
  s.line_of_sight_free = true;
  const cv::Vec3b free_corner =
      renderOnboardView(world, s, cameraPoseAt(mounted(s, cam)), cam, view)
          .image.at<cv::Vec3b>(0, 0);
  s.line_of_sight_free = false;
  const cv::Vec3b blocked_corner =
      renderOnboardView(world, s, cameraPoseAt(mounted(s, cam)), cam, view)
          .image.at<cv::Vec3b>(0, 0);
  EXPECT_NE(free_corner, blocked_corner);
  EXPECT_EQ(blocked_corner, cv::Vec3b(200, 0, 200));  // the magenta frame
}

// The time is stamped from glyphs rendered once; it must look as cv::putText draws it (an
// outline of thickness 3 in black under the white text, anti-aliased) at the same place.
TEST_P(OnboardViewTest, OverlayTextLooksAsOpenCvDrawsIt) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.visibility, w.visibility_grid, groundHeight(w.collision_grid));
  const CameraOptions cam = camera90x60(13);
  for (const double t : {3.25, 1234.5}) {
    RunSample s = sampleAt({0, 0, 2}, 0, {-6, 0, 0.4});  // the target behind: no box
    s.t = t;
    OnboardViewOptions view = plainView(320, 240);
    const cv::Mat plain =
        renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, cam)), cam, view).image;
    view.overlays = true;
    view.guide = FramingGuide::kOff;
    const cv::Mat stamped =
        renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, cam)), cam, view).image;
    // What the overlay draws: the time at the top left, its size from the image height.
    cv::Mat drawn = plain.clone();
    const double scale = 0.4;
    const cv::Point org(6, static_cast<int>(6 + 28 * scale));
    char text[32];
    std::snprintf(text, sizeof text, "t = %.1f s", t);
    cv::putText(drawn, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    cv::putText(drawn, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
    cv::Mat changed, off_by;
    cv::cvtColor(cv::abs(drawn - plain) + cv::abs(plain - drawn), changed, cv::COLOR_BGR2GRAY);
    cv::Mat diff = cv::abs(stamped - drawn) + cv::abs(drawn - stamped);
    cv::cvtColor(diff, off_by, cv::COLOR_BGR2GRAY);
    const int text_pixels = cv::countNonZero(changed > 0);
    ASSERT_GT(text_pixels, 150) << text;
    // Glyphs at integer pen positions: edges differ by part of a pixel's coverage (the blue
    // channel's difference summed over the image is 11.5 a text pixel; with the text drawn one
    // pixel to the side it is 117).
    EXPECT_LE(cv::countNonZero(off_by > 96), text_pixels / 20) << text;
    EXPECT_LE(cv::mean(diff)[0] * diff.total(), 24.0 * text_pixels) << text;
  }
}

// The framing guides are drawn as cv::line draws them (LINE_8, one pixel wide), on both sizes
// and in either colours; the time's text (the top rows) is left out of the comparison.
constexpr int kTextRows = 32;
TEST_P(OnboardViewTest, FramingGuidesLookAsOpenCvDrawsThem) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.visibility, w.visibility_grid, groundHeight(w.collision_grid));
  const CameraOptions cam = camera90x60(13);
  const RunSample s = sampleAt({0, 0, 2}, 0, {-6, 0, 0.4});  // the target behind: no box
  for (const FrameColours colours : {FrameColours::kBgr, FrameColours::kYCbCrPlanes})
    for (const FramingGuide guide : {FramingGuide::kThirds, FramingGuide::kCentre})
      for (const cv::Size size : {cv::Size(320, 240), cv::Size(100, 76)}) {
        OnboardViewOptions view = plainView(size.width, size.height);
        view.colours = colours;
        view.guide = FramingGuide::kOff;
        view.overlays = true;
        const cv::Mat plain =
            renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, cam)), cam, view).image;
        view.guide = guide;
        const cv::Mat guided =
            renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, cam)), cam, view).image;
        const int W = size.width, H = size.height;
        std::vector<std::pair<cv::Point, cv::Point>> lines;
        if (guide == FramingGuide::kThirds) {
          for (int k = 1; k <= 2; ++k) {
            lines.push_back({{k * W / 3, 0}, {k * W / 3, H - 1}});
            lines.push_back({{0, k * H / 3}, {W - 1, k * H / 3}});
          }
        } else {
          const int c = std::max(4, H / 20);
          lines.push_back({{W / 2 - c, H / 2}, {W / 2 + c, H / 2}});
          lines.push_back({{W / 2, H / 2 - c}, {W / 2, H / 2 + c}});
        }
        cv::Mat drawn = plain.clone();
        drawInColours(drawn, colours, cv::Scalar(235, 235, 235),
                      [&](cv::Mat& m, const cv::Scalar& c) {
                        for (const auto& [a, b] : lines) cv::line(m, a, b, c, 1, cv::LINE_8);
                      });
        // Below the text (whose blend over a line differs), as one channel (the three of a BGR
        // image side by side).
        const auto below = [&](const cv::Mat& m) {
          const int h = colours == FrameColours::kBgr ? H : 3 * H;
          return m.reshape(1).rowRange(kTextRows, h);
        };
        const cv::Mat changed = below(guided) != below(plain),
                      expected = below(drawn) != below(plain),
                      differ = below(guided) != below(drawn);
        EXPECT_GT(cv::countNonZero(expected), guide == FramingGuide::kThirds ? W + H : 16);
        EXPECT_EQ(cv::countNonZero(differ), 0) << size << " " << static_cast<int>(guide);
        EXPECT_EQ(cv::countNonZero(changed != expected), 0);
      }
}

TEST_P(OnboardViewTest, ThreadCountDoesNotChangeTheFrame) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.collision, w.collision_grid, groundHeight(w.collision_grid));
  const OnboardWorld& world = rw.world;
  const CameraOptions cam = camera90x60(13);
  const RunSample s = sampleAt({0, 0, 2}, 0.2, {5, 1, 0.4});
  OnboardViewOptions view = plainView(96, 72);
  view.overlays = true;
  view.threads = 1;
  const OnboardFrame a = renderOnboardView(world, s, cameraPoseAt(mounted(s, cam)), cam, view);
  view.threads = 5;
  const OnboardFrame b = renderOnboardView(world, s, cameraPoseAt(mounted(s, cam)), cam, view);
  EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.kind, b.kind, cv::NORM_INF), 0);
  cv::Mat diff = a.depth != b.depth;  // +inf compares equal to itself
  EXPECT_EQ(cv::countNonZero(diff), 0);
}

// Frames rendered in YCbCr planes (as the video is) are the BGR frames to the rounding of the
// colour conversion: the shading, the target and every overlay (guide, box, blocked marker,
// text) with converted colours. Compared both ways: the planes converted to BGR against the BGR
// frame, and the BGR frame converted to planes against the planes; on a width that is no
// multiple of eight too. Rendered without the depth and kinds, the image is the same.
TEST_P(OnboardViewTest, YCbCrPlanesMatchTheBgrFrame) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.collision, w.collision_grid, groundHeight(w.collision_grid));
  const CameraOptions cam = camera90x60(13);
  for (const bool free : {true, false})
    for (const int width : {320, 100}) {
      RunSample s = sampleAt({0, 0, 2}, 0.2, {5, 1, 0.4});
      s.line_of_sight_free = free;
      OnboardViewOptions view = plainView(width, width * 3 / 4);
      view.overlays = true;
      const OnboardFrame bgr =
          renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, cam)), cam, view);
      view.colours = FrameColours::kYCbCrPlanes;
      const OnboardFrame planes =
          renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, cam)), cam, view);
      ASSERT_EQ(planes.image.type(), CV_8U);
      ASSERT_EQ(planes.image.rows, 3 * view.height);
      ASSERT_EQ(planes.image.cols, view.width);
      EXPECT_LE(cv::norm(planesToBgr(planes.image), bgr.image, cv::NORM_INF), kYCbCrRoundTripTol)
          << free << " " << width;
      EXPECT_LE(cv::norm(bgrToPlanes(bgr.image), planes.image, cv::NORM_INF), kColourRoundingTol)
          << free << " " << width;
      // The target shows, and the depth and kinds are the same.
      EXPECT_GT(cv::countNonZero(bgr.kind == static_cast<int>(PixelKind::kTarget)), 20);
      EXPECT_EQ(cv::norm(bgr.kind, planes.kind, cv::NORM_INF), 0);
      EXPECT_EQ(cv::countNonZero(bgr.depth != planes.depth), 0);
      // Without the depth and the kinds (as the video renders): the same image.
      view.depth_and_kind = false;
      const OnboardFrame image_only =
          renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, cam)), cam, view);
      EXPECT_TRUE(image_only.depth.empty());
      EXPECT_TRUE(image_only.kind.empty());
      EXPECT_EQ(cv::norm(image_only.image, planes.image, cv::NORM_INF), 0);
    }
}

TEST(OnboardView, ColourConversionIsJpegs) {
  // JFIF's full-range YCbCr: white, black, and the primaries.
  const auto near = [](const cv::Vec3d& a, const cv::Vec3d& b) { return cv::norm(a - b) < 0.01; };
  EXPECT_TRUE(near(toYCbCr({255, 255, 255}), {255, 128, 128}));
  EXPECT_TRUE(near(toYCbCr({0, 0, 0}), {0, 128, 128}));
  EXPECT_TRUE(near(toYCbCr({0, 0, 255}), {76.245, 84.972, 255.5}));  // red
  EXPECT_TRUE(near(toYCbCr({255, 0, 0}), {29.07, 255.5, 107.265}));  // blue
  // Round trips of an image through the planes: within the rounding of OpenCV's conversion.
  cv::Mat bgr(12, 10, CV_8UC3);
  cv::randu(bgr, 0, 256);
  const cv::Mat planes = bgrToPlanes(bgr);
  ASSERT_EQ(planes.rows, 36);
  for (int v = 0; v < 12; ++v)
    for (int u = 0; u < 10; ++u) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(v, u);
      const cv::Vec3d y = toYCbCr(
          {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])});
      for (int k = 0; k < 3; ++k)
        EXPECT_LE(std::abs(planes.at<std::uint8_t>(k * 12 + v, u) - y[k]), 1.0) << u << "," << v;
    }
  EXPECT_LE(cv::norm(planesToBgr(planes), bgr, cv::NORM_INF), kYCbCrRoundTripTol);
  EXPECT_THROW(bgrToPlanes(planes), std::invalid_argument);
  EXPECT_THROW(planesToBgr(bgr), std::invalid_argument);
}

// The raster shades eight pixels at a time; a width that is not a multiple of eight ends in lanes
// shaded twice. A frame 100 px wide and one 104 px wide whose field of view is widened by 104 / 100
// in tangent cast the same rays through column u of the first and column u + 2 of the second: the
// two agree pixel for pixel (to the rounding of the fields of view), the last columns included.
TEST(OnboardView, RasterShadesTheLastColumnsOfAnyWidth) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.collision, w.collision_grid, groundHeight(w.collision_grid));
  const CameraOptions narrow = camera90x60(13);
  CameraOptions wide = narrow;
  wide.hfov = 2 * std::atan(1.04 * std::tan(0.5 * narrow.hfov));
  const RunSample s = sampleAt({0, 0, 2}, 0.2, {5, 1, 0.4});
  OnboardViewOptions view;
  view.overlays = false;
  view.height = 60;
  view.width = 100;
  const OnboardFrame a =
      renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, narrow)), narrow, view);
  view.width = 104;
  const OnboardFrame b = renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, wide)), wide, view);
  const cv::Rect shared(2, 0, 100, 60);
  cv::Mat colour_diff;
  cv::absdiff(a.image, b.image(shared), colour_diff);
  EXPECT_LE(cv::norm(colour_diff, cv::NORM_INF), kColourRoundingTol);
  const cv::Mat kinds_differ = a.kind != b.kind(shared);
  EXPECT_LE(cv::countNonZero(kinds_differ), kMaxRoundingKindChanges);
  int target = 0;
  for (int v = 0; v < a.kind.rows; ++v)
    for (int u = 0; u < a.kind.cols; ++u)
      target += a.kind.at<std::uint8_t>(v, u) == static_cast<std::uint8_t>(PixelKind::kTarget);
  EXPECT_GT(target, 0);  // the target's pixels are shaded by the same pass
  for (int v = 0; v < 60; ++v)
    for (int u = 92; u < 100; ++u) {  // the lanes shaded twice
      const float da = a.depth.at<float>(v, u), db = b.depth.at<float>(v, u + 2);
      if (std::isinf(da) || std::isinf(db))
        EXPECT_EQ(da, db) << u << "," << v;  // sky in both
      else
        EXPECT_NEAR(da, db, kDepthTol) << u << "," << v;
    }
}

// The target's capsule is ray-cast by the sphere tracer one ray at a time (rayCapsule and
// capsuleNormal) and by the raster a row at a time: where both show the target, its depth and
// its lit colour agree, for a sphere (aim = target) and for an upright capsule, near and far.
// The frame of `s` under the mounted camera `cam` at 160 x 120 without overlays (the target's
// radius 0.3 m), by the raster and by the sphere tracer.
std::pair<OnboardFrame, OnboardFrame> renderBoth(const OnboardWorld& world, const RunSample& s,
                                                 const CameraOptions& cam) {
  OnboardViewOptions view;
  view.width = 160;
  view.height = 120;
  view.overlays = false;
  view.target_radius = 0.3;
  view.renderer = OnboardRenderer::kRaster;
  OnboardFrame raster = renderOnboardView(world, s, cameraPoseAt(mounted(s, cam)), cam, view);
  view.renderer = OnboardRenderer::kSphereTrace;
  OnboardFrame traced = renderOnboardView(world, s, cameraPoseAt(mounted(s, cam)), cam, view);
  return {std::move(raster), std::move(traced)};
}

// The raster ray-casts the target's capsule over a pixel box only (the union of its end spheres'
// image boxes): every pixel the sphere tracer (which tests the capsule on every ray) shows as the
// target, the raster shows too, wherever the capsule stands: near, far, slanted, partly outside
// the image, from a pitched camera.
TEST(OnboardView, RasterFindsEveryPixelOfTheTarget) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.visibility, w.visibility_grid, groundHeight(w.collision_grid));
  const CameraOptions cam = camera90x60(25);
  const auto target_kind = static_cast<std::uint8_t>(PixelKind::kTarget);
  int frames = 0;
  long target_pixels = 0;
  for (const TPoint3D target : {TPoint3D(1.2, 0.2, 1.2), TPoint3D(3, 2.4, 0.4),
                                TPoint3D(6, -3.5, 1), TPoint3D(2.5, -1.8, 2.2)})
    for (const TPoint3D rise : {TPoint3D(0, 0, 0), TPoint3D(0, 0, 0.9), TPoint3D(0.6, 0.5, 0.4)})
      for (const double yaw : {0.0, 0.5}) {
        RunSample s = sampleAt({0, 0, 2}, yaw, target);
        s.aim = target + rise;
        const auto [raster, traced] = renderBoth(rw.world, s, cam);
        const int shown = cv::countNonZero(traced.kind == target_kind);
        const int missed =
            cv::countNonZero((traced.kind == target_kind) & (raster.kind != target_kind));
        EXPECT_LE(missed, kMaxRoundingKindChanges) << target.asString() << " yaw " << yaw;
        target_pixels += shown;
        ++frames;
      }
  EXPECT_EQ(frames, 24);
  EXPECT_GT(target_pixels, 5000);
}

TEST(OnboardView, RasterAndSphereTracerDrawTheTargetAlike) {
  const auto& w = wallWorld();
  const RenderWorld rw(w.visibility, w.visibility_grid, groundHeight(w.collision_grid));
  const CameraOptions cam = camera90x60(13);
  int compared = 0;
  for (const TPoint3D target : {TPoint3D(2, 0.3, 0.4), TPoint3D(5, 1, 0.4), TPoint3D(6, -2, 1)}) {
    for (const double rise : {0.0, 0.9}) {
      RunSample s = sampleAt({0, 0, 2}, std::atan2(target.y, target.x), target);
      s.aim = target + TPoint3D(0, 0, rise);
      const auto [raster, traced] = renderBoth(rw.world, s, cam);
      int both = 0, alike = 0;
      for (int v = 0; v < 120; ++v)
        for (int u = 0; u < 160; ++u) {
          const auto target_kind = static_cast<std::uint8_t>(PixelKind::kTarget);
          if (raster.kind.at<std::uint8_t>(v, u) != target_kind ||
              traced.kind.at<std::uint8_t>(v, u) != target_kind)
            continue;
          ++both;
          EXPECT_NEAR(raster.depth.at<float>(v, u), traced.depth.at<float>(v, u), kCapsuleDepthTol)
              << u << "," << v;
          const cv::Vec3b a = raster.image.at<cv::Vec3b>(v, u),
                          b = traced.image.at<cv::Vec3b>(v, u);
          alike += cv::norm(cv::Vec3i(a) - cv::Vec3i(b), cv::NORM_INF) <= kColourRoundingTol;
        }
      EXPECT_GT(both, 20) << target.asString() << " rise " << rise;
      EXPECT_EQ(alike, both) << target.asString() << " rise " << rise;
      compared += both;
    }
  }
  EXPECT_GT(compared, 1000);
}

TEST_P(OnboardViewTest, RejectsAnEmptyFieldAndBadSizes) {
  const auto& w = wallWorld();
  const RunSample s = sampleAt({0, 0, 2}, 0, {5, 0, 0.4});
  const CameraOptions cam = camera90x60(13);
  EXPECT_THROW(
      renderOnboardView(OnboardWorld{}, s, cameraPoseAt(mounted(s, cam)), cam, plainView(32, 24)),
      std::invalid_argument);
  const RenderWorld rw(w.visibility, w.visibility_grid, 0);
  EXPECT_THROW(renderOnboardView(rw.world, s, cameraPoseAt(mounted(s, cam)), cam, plainView(0, 24)),
               std::invalid_argument);
}

TEST(OnboardView, CameraPoseComesFromTheSampleAndTheMount) {
  const CameraOptions cam = camera90x60(17);
  const RunSample s = sampleAt({1, 2, 3}, 0.4, {0, 0, 0});
  const CameraPose p = cameraPoseAt(mounted(s, cam));
  EXPECT_EQ(p.position, s.chaser);
  EXPECT_EQ(p.yaw, 0.4);
  EXPECT_EQ(p.pitch_down, cam.pitch_down);
}

// The two renderers draw the same voxels two independent ways: on random worlds seen from
// random free poses, nearly every pixel shows the same kind, and where both show a surface their
// depths agree (they differ at silhouettes and where the trilinear field rounds voxel edges).
// A random camera pose in the free space of a random world (made by randomBlocks over
// [-4, 12] x [-5, 5] x [0, 4]) and a sample whose target stands on its floor.
std::pair<RunSample, CameraPose> randomView(std::mt19937& rng, const testing_worlds::World& w) {
  std::uniform_real_distribution<double> ux(-3.5, 11.5), uy(-4.5, 4.5), uz(0.5, 3.5),
      yaw(-M_PI, M_PI), pitch(-0.2, 0.6);
  while (true) {
    const TPoint3D chaser(ux(rng), uy(rng), uz(rng));
    if (w.collision.distance(chaser) < 0.3) continue;
    RunSample s = sampleAt(chaser, yaw(rng), {ux(rng), uy(rng), 0.3});
    s.aim = s.target + TPoint3D(0, 0, 0.5);
    const CameraPose pose{chaser, s.yaw, pitch(rng)};
    return {s, pose};
  }
}

TEST(OnboardView, RasterAgreesWithTheSphereTracerOnRandomWorlds) {
  std::mt19937 rng(11);
  const auto blocks =
      testing_worlds::randomBlocks(rng, {0, -4, 0}, {10, 4, 3}, 14, {{-2, 0, 1.5}}, 1.0);
  const auto w = makeWorld({-4, -5, 0}, {12, 5, 4}, kRes, blocks);
  const CameraOptions cam = camera90x60(13);
  std::vector<double> depth_errors;
  long agree = 0, pixels = 0;
  int frames = 0;
  for (const bool floor : {true, false}) {
    const RenderWorld rw(floor ? w.collision : w.visibility,
                         floor ? w.collision_grid : w.visibility_grid,
                         groundHeight(w.collision_grid));
    for (int n = 0; n < 12; ++n) {
      const auto [s, pose] = randomView(rng, w);
      OnboardViewOptions view;
      view.width = 160;
      view.height = 120;
      view.overlays = false;
      view.renderer = OnboardRenderer::kRaster;
      const OnboardFrame a = renderOnboardView(rw.world, s, pose, cam, view);
      view.renderer = OnboardRenderer::kSphereTrace;
      const OnboardFrame b = renderOnboardView(rw.world, s, pose, cam, view);
      ++frames;
      for (int v = 0; v < view.height; ++v)
        for (int u = 0; u < view.width; ++u) {
          const auto ka = a.kind.at<std::uint8_t>(v, u), kb = b.kind.at<std::uint8_t>(v, u);
          ++pixels;
          if (ka != kb) continue;
          ++agree;
          if (ka != static_cast<std::uint8_t>(PixelKind::kSky))
            depth_errors.push_back(std::abs(a.depth.at<float>(v, u) - b.depth.at<float>(v, u)));
        }
    }
  }
  ASSERT_EQ(frames, 24);
  std::sort(depth_errors.begin(), depth_errors.end());
  ASSERT_GT(depth_errors.size(), static_cast<std::size_t>(pixels / 2));
  const double agreement = static_cast<double>(agree) / pixels;
  const double median = depth_errors[depth_errors.size() / 2],
               p99 = depth_errors[depth_errors.size() * 99 / 100];
  EXPECT_GE(agreement, kRendererKindAgreement);
  EXPECT_LE(median, kDepthTol);
  EXPECT_LE(p99, kRendererDepthP99Tol);
  std::printf("kind agreement %.4f, depth error median %.4f m, p99 %.4f m\n", agreement, median,
              p99);
}

// The raster keeps the nearest surface of every pixel whatever the order its quads are drawn in:
// the mesh with its chunks and the quads within each chunk reversed gives the same frame, pixel
// for pixel (image, depth and kind), on random worlds and image widths that are no multiple of
// the depth test's eight lanes.
TEST(OnboardView, RasterFrameDoesNotDependOnTheOrderOfTheQuads) {
  std::mt19937 rng(23);
  const auto blocks =
      testing_worlds::randomBlocks(rng, {0, -4, 0}, {10, 4, 3}, 14, {{-2, 0, 1.5}}, 1.0);
  const auto w = makeWorld({-4, -5, 0}, {12, 5, 4}, kRes, blocks);
  const VoxelMesh mesh = meshOccupiedVoxels(w.visibility_grid);
  VoxelMesh reversed = mesh;
  reversed.quads.clear();
  reversed.chunks.clear();
  for (auto ch = mesh.chunks.rbegin(); ch != mesh.chunks.rend(); ++ch) {
    VoxelMeshChunk c = *ch;
    c.begin = reversed.quads.size();
    for (std::size_t i = ch->end; i-- > ch->begin;) reversed.quads.push_back(mesh.quads[i]);
    c.end = reversed.quads.size();
    reversed.chunks.push_back(c);
  }
  ASSERT_EQ(reversed.quads.size(), mesh.quads.size());
  ASSERT_GT(mesh.chunks.size(), 1u);
  const double ground_z = groundHeight(w.collision_grid);
  const OnboardWorld forward{nullptr, ground_z, &mesh}, backward{nullptr, ground_z, &reversed};
  const CameraOptions cam = camera90x60(13);
  long target_pixels = 0;
  for (int n = 0; n < 12; ++n) {
    const auto [s, pose] = randomView(rng, w);
    OnboardViewOptions view;
    view.width = n % 2 ? 160 : 101;
    view.height = 120;
    view.threads = 1;
    const OnboardFrame a = renderOnboardView(forward, s, pose, cam, view);
    const OnboardFrame b = renderOnboardView(backward, s, pose, cam, view);
    EXPECT_EQ(cv::norm(a.image, b.image, cv::NORM_INF), 0) << n;
    EXPECT_EQ(cv::norm(a.kind, b.kind, cv::NORM_INF), 0) << n;
    EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0) << n;
    target_pixels += cv::countNonZero(a.kind == static_cast<int>(PixelKind::kTarget));
  }
  EXPECT_GT(target_pixels, 0);  // the target's pixels are keyed too
}

INSTANTIATE_TEST_SUITE_P(Renderers, OnboardViewTest,
                         ::testing::Values(OnboardRenderer::kRaster, OnboardRenderer::kSphereTrace),
                         [](const ::testing::TestParamInfo<OnboardRenderer>& p) {
                           return p.param == OnboardRenderer::kRaster ? "raster" : "sphere_trace";
                         });

}  // namespace
}  // namespace cinechaser
