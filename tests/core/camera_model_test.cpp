#include <cinechaser/core/CameraModel.h>
#include <gtest/gtest.h>

#include <mrpt/config/CConfigFileMemory.h>

#include <cmath>
#include <string>
#include <tuple>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

constexpr double kTol = 1e-9;

TEST(CameraModel, OpticalAxisIsPitchedDown) {
  CameraOptions cam;  // 13 deg down, 90 x 60 deg
  const mrpt::math::TPoint3D c{0, 0, 2};
  // Straight ahead along yaw, below by tan(13 deg): on the axis.
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, cam.pitch_down, {1, 0, 2 - std::tan(cam.pitch_down)}));
  // Behind the camera.
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, cam.pitch_down, {-1, 0, 2}));
  // Vertical limits: 13 + 30 = 43 deg below the horizon is the lower edge.
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, cam.pitch_down, {1, 0, 2 - std::tan(42.0 * M_PI / 180)}));
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, cam.pitch_down, {1, 0, 2 - std::tan(44.0 * M_PI / 180)}));
  // Upper edge: 30 - 13 = 17 deg above the horizon.
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, cam.pitch_down, {1, 0, 2 + std::tan(16.0 * M_PI / 180)}));
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, cam.pitch_down, {1, 0, 2 + std::tan(18.0 * M_PI / 180)}));
  // Yaw turns the view: a point on +y is seen with yaw = 90 deg, not with yaw = 0 beyond 45 deg.
  const double down = std::tan(cam.pitch_down);
  EXPECT_TRUE(inFieldOfView(cam, c, M_PI / 2, cam.pitch_down, {0, 1, 2 - down}));
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, cam.pitch_down, {1, 1.1, 2 - down}));
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, cam.pitch_down, {1, 0.9, 2 - down}));
}

TEST(CameraModel, PitchAndMarginMoveTheImageEdges) {
  CameraOptions cam;
  const mrpt::math::TPoint3D c{0, 0, 2};
  const mrpt::math::TPoint3D p50{1, 0, 2 - std::tan(50.0 * M_PI / 180)};  // 50 deg below
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, cam.pitch_down, p50));
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, 25.0 * M_PI / 180, p50));  // lower edge at 55 deg
  // 40 deg below is inside the image but within 5 deg of its lower edge (43 deg).
  const mrpt::math::TPoint3D p40{1, 0, 2 - std::tan(40.0 * M_PI / 180)};
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, cam.pitch_down, p40));
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, cam.pitch_down, p40, cam.margin));
  // A fixed camera ignores the planned pitch; a gimbal takes it.
  EXPECT_DOUBLE_EQ(cam.pitchOf(0.7), cam.pitch_down);
  cam.gimbal = true;
  EXPECT_DOUBLE_EQ(cam.pitchOf(0.7), 0.7);
}

TEST(CameraModel, DepressionWindowByHand) {
  CameraOptions cam;  // 13 deg, vfov 60, margin 5: 13 -+ 25 deg
  auto [lo, hi] = cam.depressionWindow();
  EXPECT_NEAR(lo, -12.0 * M_PI / 180, kTol);
  EXPECT_NEAR(hi, 38.0 * M_PI / 180, kTol);
  cam.gimbal = true;  // pitch -20..80 deg: -45..90 (clamped)
  std::tie(lo, hi) = cam.depressionWindow();
  EXPECT_NEAR(lo, -45.0 * M_PI / 180, kTol);
  EXPECT_NEAR(hi, M_PI / 2, kTol);
  EXPECT_NEAR(depression({0, 0, 2}, {1, 0, 1}), M_PI / 4, kTol);
  EXPECT_NEAR(depression({0, 0, 0}, {0, 3, std::sqrt(3.0)}), -M_PI / 6, kTol);
}

TEST(CameraModel, FramingErrorByHand) {
  CameraOptions cam;  // centre
  const mrpt::math::TPoint3D c{0, 0, 0};
  // On the optical axis: 0. Straight ahead at the horizon: the pitch.
  EXPECT_NEAR(framingError(cam, c, 0.0, cam.pitch_down,
                           {std::cos(cam.pitch_down), 0, -std::sin(cam.pitch_down)}),
              0.0, 1e-7);
  EXPECT_NEAR(framingError(cam, c, 0.0, cam.pitch_down, {5, 0, 0}), cam.pitch_down, kTol);
  // 90 deg to the left at the axis' depression: 90 deg off.
  EXPECT_NEAR(framingError(cam, c, 0.0, 0.0, {0, 2, 0}), M_PI / 2, kTol);
  // Thirds: the desired ray is left by atan(tan(45)/3) and down by atan(tan(30)/3).
  cam.framing = CameraOptions::Framing::kThirds;
  EXPECT_NEAR(cam.desiredLeft(), std::atan(1.0 / 3), kTol);
  EXPECT_NEAR(cam.desiredDown(), std::atan(std::tan(M_PI / 6) / 3), kTol);
  // With pitch 0 and yaw 0 the desired ray is (1, 1/3, -tan(30)/3).
  const mrpt::math::TPoint3D w{1, 1.0 / 3, -std::tan(M_PI / 6) / 3};
  EXPECT_NEAR(framingError(cam, c, 0.0, 0.0, w * 4.0), 0.0, 1e-7);
  EXPECT_NEAR(framingError(cam, c, 0.0, 0.0, {1, 0, 0}), std::acos(1 / w.norm()), kTol);
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, 0.0, w, cam.margin));
}

TEST(CameraModel, ValidateNamesTheKey) {
  CameraOptions cam;
  cam.margin = 35.0 * M_PI / 180;  // more than half the vertical field of view
  EXPECT_THROW(cam.validate("camera"), ConfigError);
  cam = CameraOptions();
  cam.gimbal = true;
  cam.pitch_down = 85.0 * M_PI / 180;  // outside the gimbal range (max 80)
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { cam.validate("camera"); },
                                                  {"[camera] pitch_down"}));
  cam.pitch_down = 13.0 * M_PI / 180;
  cam.gimbal_rate = 0;
  EXPECT_THROW(cam.validate("camera"), ConfigError);
  cam = CameraOptions();
  mrpt::config::CConfigFileMemory ini("[camera]\nframing = thirds\ngimbal = true\n");
  loadOptionsStrict(cam, ini, "camera");
  EXPECT_EQ(cam.framing, CameraOptions::Framing::kThirds);
  EXPECT_TRUE(cam.gimbal);
  mrpt::config::CConfigFileMemory bad("[camera]\nframing = golden\n");
  EXPECT_THROW(loadOptionsStrict(cam, bad, "camera"), ConfigError);
}

}  // namespace
}  // namespace cinechaser
