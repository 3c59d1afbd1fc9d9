#include <cinechaser/simulation/CameraModel.h>
#include <cinechaser/simulation/ScriptedTarget.h>
#include <gtest/gtest.h>

#include <cmath>

namespace cinechaser {
namespace {

constexpr double kTol = 1e-9;

TEST(CameraModel, OpticalAxisIsPitchedDown) {
  CameraOptions cam;  // 13 deg down, 90 x 60 deg
  const mrpt::math::TPoint3D c{0, 0, 2};
  // Straight ahead along yaw, below by tan(13 deg): on the axis.
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, {1, 0, 2 - std::tan(cam.pitch_down)}));
  // Behind the camera.
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, {-1, 0, 2}));
  // Vertical limits: 13 + 30 = 43 deg below the horizon is the lower edge.
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, {1, 0, 2 - std::tan(42.0 * M_PI / 180)}));
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, {1, 0, 2 - std::tan(44.0 * M_PI / 180)}));
  // Upper edge: 30 - 13 = 17 deg above the horizon.
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, {1, 0, 2 + std::tan(16.0 * M_PI / 180)}));
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, {1, 0, 2 + std::tan(18.0 * M_PI / 180)}));
  // Yaw turns the view: a point on +y is seen with yaw = 90 deg, not with yaw = 0 beyond 45 deg.
  const double down = std::tan(cam.pitch_down);
  EXPECT_TRUE(inFieldOfView(cam, c, M_PI / 2, {0, 1, 2 - down}));
  EXPECT_FALSE(inFieldOfView(cam, c, 0.0, {1, 1.1, 2 - down}));
  EXPECT_TRUE(inFieldOfView(cam, c, 0.0, {1, 0.9, 2 - down}));
}

TEST(ScriptedTarget, ConstantSpeedAndPauses) {
  ScriptedTargetSpec s;
  s.waypoints = {{0, 0, 0}, {3, 0, 0}, {3, 4, 0}};
  s.speed = 0.5;
  s.pauses = {0, 2, 0};
  const auto traj = scriptedTargetTrajectory(s);
  EXPECT_NEAR(traj.endTime(), 6 + 2 + 8, kTol);
  EXPECT_NEAR(traj.position(3).x, 1.5, kTol);
  EXPECT_NEAR(traj.position(7).x, 3, kTol);  // paused
  EXPECT_NEAR(traj.position(7).y, 0, kTol);
  EXPECT_NEAR(traj.position(10).y, 1, kTol);
  s.speed_factors = {2, 1};
  EXPECT_NEAR(scriptedTargetTrajectory(s).endTime(), 3 + 2 + 8, kTol);
}

TEST(ScriptedTarget, RejectsBadSpecs) {
  ScriptedTargetSpec s;
  s.waypoints = {{0, 0, 0}};
  EXPECT_THROW(scriptedTargetTrajectory(s), std::invalid_argument);
  s.waypoints = {{0, 0, 0}, {0, 0, 0}};
  EXPECT_THROW(scriptedTargetTrajectory(s), std::invalid_argument);
  s.waypoints = {{0, 0, 0}, {1, 0, 0}};
  s.speed = 0;
  EXPECT_THROW(scriptedTargetTrajectory(s), std::invalid_argument);
  s.speed = 1;
  s.pauses = {1};
  EXPECT_THROW(scriptedTargetTrajectory(s), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
