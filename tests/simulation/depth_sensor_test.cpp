#include <cinechaser/core/Options.h>
#include <cinechaser/simulation/DepthSensor.h>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

constexpr double kRes = 0.1;
constexpr double kEps = 1e-9;

/// A box world: cells with centres in x in [2, 3], y in [-1, 1], z in [0, 2] occupied (faces on
/// cell boundaries: x = 2, y = +-1, z = 2), in a grid over [-1, 4] x [-2, 2] x [0, 3].
OccupancyGrid boxWorld() {
  OccupancyGrid grid(GridGeometry::covering({-1, -2, 0}, {4, 2, 3}, kRes));
  const GridGeometry& g = grid.geometry();
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = g.cellCenter(i, j, k);
        if (c.x > 2 && c.x < 3 && c.y > -1 && c.y < 1 && c.z > 0 && c.z < 2)
          grid.setCell(i, j, k, OccupancyGrid::kOccupied);
      }
  return grid;
}

MappingOptions sensorOptions(int rays_h, int rays_v) {
  MappingOptions o;
  o.range = 5.0;
  o.hfov = 60 * M_PI / 180;
  o.vfov = 40 * M_PI / 180;
  o.rays_h = rays_h;
  o.rays_v = rays_v;
  return o;
}

TEST(DepthSensor, RangesMatchHandComputedHitsOnABox) {
  const OccupancyGrid world = boxWorld();
  // 3 x 3 rays: azimuths +20, 0, -20 deg; elevations -40/3, 0, +40/3 deg.
  DepthSensor sensor(world, sensorOptions(3, 3));
  const double inset = DepthSensor::kHitInset * kRes;
  const DepthScan s = sensor.scan({{0.05, 0.05, 1.05}, 0.0, 0.0});
  ASSERT_EQ(s.sensor_hits.size() + s.world.no_hits.size(), 9u);
  ASSERT_EQ(s.sensor_hits.size(), 9u);  // the face x = 2 spans y in +-1, z in 0..2 at 1.95 m
  for (int v = 0; v < 3; ++v)
    for (int h = 0; h < 3; ++h) {
      const double az = (20.0 - 20.0 * h) * M_PI / 180,
                   el = (-40.0 / 3 + 40.0 / 3 * v) * M_PI / 180;
      const double dx = std::cos(el) * std::cos(az);
      const double expected = (2.0 - 0.05) / dx + inset;  // the face x = 2
      const auto& p = s.sensor_hits[static_cast<std::size_t>(3 * v + h)];
      EXPECT_NEAR(p.norm(), expected, 1e-9) << "ray " << h << "," << v;
      EXPECT_NEAR(p.y / p.x, std::tan(az), 1e-9);
      const auto& w = s.world.hits[static_cast<std::size_t>(3 * v + h)];
      EXPECT_NEAR(w.x, 2.0 + inset * dx, 1e-9);
    }
}

TEST(DepthSensor, YawPitchAndRangeDecideWhatIsHit) {
  const OccupancyGrid world = boxWorld();
  DepthSensor sensor(world, sensorOptions(1, 1));
  const double inset = DepthSensor::kHitInset * kRes;
  // Looking along +y from beside the box: the face y = -1 at 1 m.
  DepthScan s = sensor.scan({{2.55, -2.0, 1.0}, M_PI / 2, 0.0});
  ASSERT_EQ(s.sensor_hits.size(), 1u);
  EXPECT_NEAR(s.sensor_hits[0].x, 1.0 + inset, 1e-9);
  EXPECT_NEAR(s.world.hits[0].y, -1.0 + inset, 1e-9);
  // Pitched 45 deg down from above the box (z = 2.5): the top face z = 2 at 0.5 / sin 45.
  s = sensor.scan({{2.0, 0.0, 2.5}, 0.0, M_PI / 4});
  ASSERT_EQ(s.sensor_hits.size(), 1u);
  EXPECT_NEAR(s.sensor_hits[0].norm(), 0.5 * std::sqrt(2.0) + inset, 1e-9);
  // Looking away: no return within 5 m; the ray is cleared up to the range.
  s = sensor.scan({{0.0, 0.0, 1.0}, M_PI, 0.0});
  EXPECT_TRUE(s.sensor_hits.empty());
  ASSERT_EQ(s.world.no_hits.size(), 1u);
  EXPECT_NEAR(s.world.no_hits[0].x, -5.0, kEps);
  // The box 1.95 m ahead but the range 1.5 m: no return.
  MappingOptions o = sensorOptions(1, 1);
  o.range = 1.5;
  DepthSensor short_sensor(world, o);
  EXPECT_TRUE(short_sensor.scan({{0.05, 0.05, 1.05}, 0, 0}).sensor_hits.empty());
}

TEST(DepthSensor, NoiseIsGaussianWithTheSetSpreadAndReproducible) {
  const OccupancyGrid world = boxWorld();
  MappingOptions o = sensorOptions(1, 1);
  o.noise_std = 0.02;
  o.seed = 4;
  DepthSensor a(world, o), b(world, o);
  const double exact = 1.95 + DepthSensor::kHitInset * kRes;
  double sum = 0, sum2 = 0;
  constexpr int kScans = 4000;
  for (int n = 0; n < kScans; ++n) {
    const DepthScan sa = a.scan({{0.05, 0.05, 1.05}, 0, 0});
    const DepthScan sb = b.scan({{0.05, 0.05, 1.05}, 0, 0});
    ASSERT_EQ(sa.sensor_hits.size(), 1u);
    ASSERT_EQ(sa.sensor_hits[0].x, sb.sensor_hits[0].x);
    const double e = sa.sensor_hits[0].x - exact;
    sum += e, sum2 += e * e;
  }
  const double mean = sum / kScans, sd = std::sqrt(sum2 / kScans - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4 * 0.02 / std::sqrt(kScans));
  EXPECT_NEAR(sd, 0.02, 0.002);
}

TEST(DepthSensor, LookDecidesTheYawFromTravelCameraAndForecast) {
  using Look = MappingOptions::Look;
  const mrpt::math::TPoint3D at{1, 2, 1.2};
  const Eigen::Vector2d moving{0, 0.5}, slow{0.1, 0.1};  // 0.5 m/s north; below 0.2 m/s
  const double camera = -0.3;
  const std::optional<mrpt::math::TPoint3D> ahead = mrpt::math::TPoint3D{4, 5, 0.3};
  const double towards = std::atan2(5 - 2, 4 - 1);  // pi / 4
  for (std::size_t scan = 0; scan < 4; ++scan) {
    EXPECT_DOUBLE_EQ(sensorYaw(Look::kCamera, at, moving, camera, ahead, scan), camera);
    EXPECT_DOUBLE_EQ(sensorYaw(Look::kTravel, at, moving, camera, ahead, scan), M_PI / 2);
    EXPECT_DOUBLE_EQ(sensorYaw(Look::kTravel, at, slow, camera, ahead, scan), camera);
    // forecast: the odd scans towards the forecast's end, the even ones as travel.
    const bool odd = scan % 2 == 1;
    EXPECT_DOUBLE_EQ(sensorYaw(Look::kForecast, at, moving, camera, ahead, scan),
                     odd ? towards : M_PI / 2);
    EXPECT_DOUBLE_EQ(sensorYaw(Look::kForecast, at, slow, camera, ahead, scan),
                     odd ? towards : camera);
    // Without a forecast, or with its end straight above or below the drone: as travel.
    EXPECT_DOUBLE_EQ(sensorYaw(Look::kForecast, at, moving, camera, std::nullopt, scan), M_PI / 2);
    EXPECT_DOUBLE_EQ(
        sensorYaw(Look::kForecast, at, slow, camera, mrpt::math::TPoint3D{1, 2, 0.3}, scan),
        camera);
  }
}

TEST(DepthSensor, InvalidOptionsAreRejectedNamingTheKey) {
  const OccupancyGrid world = boxWorld();
  MappingOptions o = sensorOptions(0, 3);
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { DepthSensor s(world, o); },
                                                  {"[mapping] rays_h = 0"}));
}

}  // namespace
}  // namespace cinechaser
