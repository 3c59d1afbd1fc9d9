#include <cinechaser/simulation/ScriptedTarget.h>
#include <gtest/gtest.h>

#include <cmath>

namespace cinechaser {
namespace {

constexpr double kTol = 1e-9;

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
