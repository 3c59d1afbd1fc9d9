#include <cinechaser/io/RawlogReader.h>
#include <cinechaser/world/DepthRawlogMap.h>
#include <cinechaser/world/WorldMap.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservation3DRangeScan.h>
#include <mrpt/obs/CObservationPointCloud.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

bool depthScanOf(const mrpt::obs::CObservation& obs, int decimation, RangeScan& out) {
  out = RangeScan{};
  if (const auto* rgbd = dynamic_cast<const mrpt::obs::CObservation3DRangeScan*>(&obs)) {
    auto copy = *rgbd;  // unprojectInto needs the lazy-loaded images
    copy.load();
    if (!copy.hasRangeImage) return false;
    mrpt::maps::CSimplePointsMap points;
    mrpt::obs::T3DPointsProjectionParams pp;
    pp.takeIntoAccountSensorPoseOnRobot = true;
    mrpt::obs::TRangeImageFilterParams filter;
    pp.decimation = static_cast<uint8_t>(std::max(1, std::min(decimation, 255)));
    copy.unprojectInto(points, pp, filter);
    out.origin = copy.sensorPose.translation();
    out.hits.reserve(points.size());
    for (std::size_t n = 0; n < points.size(); ++n) {
      float x = 0, y = 0, z = 0;
      points.getPoint(n, x, y, z);
      out.hits.emplace_back(x, y, z);
    }
    return true;
  }
  if (const auto* cloud = dynamic_cast<const mrpt::obs::CObservationPointCloud*>(&obs)) {
    if (!cloud->pointcloud) return false;
    out.origin = cloud->sensorPose.translation();
    out.hits.reserve(cloud->pointcloud->size());
    for (std::size_t n = 0; n < cloud->pointcloud->size(); ++n) {
      float x = 0, y = 0, z = 0;
      cloud->pointcloud->getPoint(n, x, y, z);
      out.hits.push_back(cloud->sensorPose.composePoint(mrpt::math::TPoint3D(x, y, z)));
    }
    return true;
  }
  return false;
}

DepthRawlogMap mapFromDepthRawlog(const std::string& path, const DepthRawlogMapOptions& o) {
  if (!(o.resolution > 0) || !(o.max_range > 0) || !(o.margin >= 0) || o.decimation < 1 ||
      !std::isfinite(o.max_range + o.resolution + o.margin)) {
    std::ostringstream os;
    os << "mapFromDepthRawlog: resolution = " << o.resolution << ", max_range = " << o.max_range
       << " must be positive, margin = " << o.margin << " >= 0, decimation = " << o.decimation
       << " >= 1";
    throw std::invalid_argument(os.str());
  }
  DepthRawlogMap out;
  std::vector<RangeScan> scans;
  mrpt::math::TPoint3D lo(1e300, 1e300, 1e300), hi(-1e300, -1e300, -1e300);
  const auto grow = [&](const mrpt::math::TPoint3D& p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  };
  RawlogReader reader(path);
  RawlogReader::Entry e;
  while (reader.next(e)) {
    ++out.entries;
    std::vector<mrpt::obs::CObservation::Ptr> obs;
    if (e.observation) obs.push_back(e.observation);
    if (e.frame)
      for (const auto& f : *e.frame) obs.push_back(f);
    for (const auto& ob : obs) {
      RangeScan s;
      if (!ob || !depthScanOf(*ob, o.decimation, s) || s.hits.empty()) continue;
      grow(s.origin);
      for (const auto& p : s.hits)
        if (p.distanceTo(s.origin) <= o.max_range) grow(p);
      out.returns += s.hits.size();
      scans.push_back(std::move(s));
    }
  }
  if (scans.empty())
    throw MapLoadError(path +
                       ": no depth observation (CObservation3DRangeScan with a range "
                       "image, or CObservationPointCloud) with a return");
  OnlineMapSetup setup;
  const double r = o.resolution;
  const mrpt::math::TPoint3D snapped(std::floor((lo.x - o.margin) / r) * r,
                                     std::floor((lo.y - o.margin) / r) * r,
                                     std::floor((lo.z - o.margin) / r) * r);
  setup.geometry =
      GridGeometry::covering(snapped, {hi.x + o.margin, hi.y + o.margin, hi.z + o.margin}, r, 4e9);
  setup.start = scans.front().origin;
  setup.start_bubble = 0;
  setup.max_range = o.max_range;
  out.map = std::make_unique<OnlineMap>(setup);
  for (const auto& s : scans) out.map->insert(s);
  out.observations = scans.size();
  out.scans = std::move(scans);
  return out;
}

}  // namespace cinechaser
