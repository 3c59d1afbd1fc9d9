#include <cinechaser/world/DepthRawlogMap.h>
#include <cinechaser/world/WorldMap.h>
#include <gtest/gtest.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservationPointCloud.h>

#include <filesystem>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

const std::string kRgbd = "/usr/share/mrpt/datasets/tests_rgbd.rawlog";  // Debian's mrpt-common

TEST(DepthRawlogMap, RealRgbdFrameGivesOccupiedSurfacesAndFreeSpaceAlongItsRays) {
  if (!std::filesystem::exists(kRgbd)) GTEST_SKIP() << kRgbd << " missing (package mrpt-common)";
  DepthRawlogMapOptions o;
  o.resolution = 0.05;
  o.max_range = 6.0;
  const DepthRawlogMap m = mapFromDepthRawlog(kRgbd, o);
  ASSERT_TRUE(m.map);
  ASSERT_EQ(m.observations, 1u);  // one OPENNI2 frame
  EXPECT_GT(m.returns, 10000u);
  const OccupancyGrid& known = m.map->knownGrid();
  std::size_t occupied = 0, free = 0;
  for (std::size_t n = 0; n < known.data().size(); ++n) {
    occupied += known.cellAtIndex(n) == OccupancyGrid::kOccupied;
    free += known.cellAtIndex(n) == OccupancyGrid::kFree;
  }
  EXPECT_GT(occupied, 1000u);
  EXPECT_GT(free, occupied);  // the rays cross more cells than they end in
  // Along each ray: the cell holding its return is occupied; the cell halfway to it is free,
  // unless another ray ended there (a nearer surface seen at a grazing angle).
  const RangeScan& s = m.scans.front();
  const GridGeometry& g = known.geometry();
  std::size_t rays = 0, end_occupied = 0, mid_free = 0;
  for (std::size_t n = 0; n < s.hits.size(); n += 13) {
    const auto& p = s.hits[n];
    const double d = p.distanceTo(s.origin);
    if (d > o.max_range || d < 4 * o.resolution) continue;
    ++rays;
    const auto e = g.cellOf(p);
    end_occupied += known.cell(e[0], e[1], e[2]) == OccupancyGrid::kOccupied;
    const auto h = g.cellOf((p + s.origin) * 0.5);
    mid_free += known.cell(h[0], h[1], h[2]) == OccupancyGrid::kFree;
  }
  ASSERT_GT(rays, 1000u);
  EXPECT_GT(static_cast<double>(end_occupied) / rays, 0.95);
  EXPECT_GT(static_cast<double>(mid_free) / rays, 0.95);
  // Nothing was seen behind the sensor: the cells there stay unknown.
  const auto behind = g.cellOf({s.origin.x - 0.3, s.origin.y, s.origin.z});
  if (g.validCell(behind[0], behind[1], behind[2])) {
    EXPECT_EQ(known.cell(behind[0], behind[1], behind[2]), OccupancyGrid::kUnknown);
  }
  // The fields follow the grids exactly.
  const Esdf col = Esdf::compute(m.map->collisionGrid());
  EXPECT_EQ(col.data(), m.map->collisionField().data());
}

TEST(DepthRawlogMap, PointCloudObservationIsTakenInItsSensorFrame) {
  mrpt::obs::CObservationPointCloud obs;
  auto pts = mrpt::maps::CSimplePointsMap::Create();
  pts->insertPoint(2.0f, 0.0f, 0.0f);
  obs.pointcloud = pts;
  obs.sensorPose = mrpt::poses::CPose3D(1, 2, 3, M_PI / 2, 0, 0);
  RangeScan s;
  ASSERT_TRUE(depthScanOf(obs, 1, s));
  EXPECT_NEAR(s.origin.distanceTo({1, 2, 3}), 0.0, 1e-9);
  ASSERT_EQ(s.hits.size(), 1u);
  EXPECT_NEAR(s.hits[0].distanceTo({1, 4, 3}), 0.0, 1e-6);
}

TEST(DepthRawlogMap, RawlogWithoutDepthObservationsIsRejectedNamingIt) {
  const std::string laser = "/usr/share/mrpt/datasets/localization_demo.rawlog";
  if (!std::filesystem::exists(laser)) GTEST_SKIP() << laser << " missing (package mrpt-common)";
  EXPECT_TRUE(test::throwsMentioning<MapLoadError>(
      [&] { mapFromDepthRawlog(laser, {}); }, {"localization_demo.rawlog: no depth observation"}));
  DepthRawlogMapOptions bad;
  bad.resolution = 0;
  EXPECT_THROW(mapFromDepthRawlog(laser, bad), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
