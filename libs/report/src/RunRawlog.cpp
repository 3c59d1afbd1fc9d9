#include <cinechaser/core/Time.h>
#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/report/RunRawlog.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/maps/registerAllClasses.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/serialization/CArchive.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace cinechaser {
namespace {

mrpt::obs::CObservation::Ptr robotPose(const std::string& label, Timestamp stamp,
                                       const mrpt::math::TPoint3D& p, double yaw) {
  auto o = mrpt::obs::CObservationRobotPose::Create();
  o->sensorLabel = label;
  o->timestamp = stamp;
  o->pose.mean = mrpt::poses::CPose3D(p.x, p.y, p.z, yaw, 0, 0);
  o->pose.cov.setZero();
  return o;
}

mrpt::obs::CObservation::Ptr pointCloud(const std::string& label, Timestamp stamp,
                                        const std::vector<mrpt::math::TPoint3D>& pts) {
  auto o = mrpt::obs::CObservationPointCloud::Create();
  o->sensorLabel = label;
  o->timestamp = stamp;
  auto map = mrpt::maps::CSimplePointsMap::Create();
  map->reserve(pts.size());
  for (const auto& p : pts)
    map->insertPoint(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
  o->pointcloud = map;
  return o;
}

}  // namespace

std::map<std::string, std::size_t> writeRunRawlog(const std::string& path, const RunRecord& run) {
  mrpt::maps::registerAllClasses_mrpt_maps();
  std::vector<mrpt::obs::CObservation::Ptr> entries;
  for (const auto& o : run.observations)
    entries.push_back(robotPose(kRawlogTargetObservation, o.stamp, o.position, 0));
  for (const auto& s : run.samples) {
    const Timestamp stamp = addSeconds(run.start, s.t);
    entries.push_back(robotPose(kRawlogTargetTruth, stamp, s.target, 0));
    entries.push_back(robotPose(kRawlogDrone, stamp, s.chaser, s.yaw));
  }
  for (const auto& r : run.replans) {
    const Timestamp stamp = addSeconds(run.start, r.t);
    entries.push_back(pointCloud(kRawlogPlan, stamp, r.planned));
    if (!r.viewpoints.empty())
      entries.push_back(pointCloud(kRawlogViewpoints, stamp, r.viewpoints));
    if (!r.predicted_target.empty())
      entries.push_back(pointCloud(kRawlogPrediction, stamp, r.predicted_target));
  }
  for (const auto& sc : run.scans) {
    auto o = pointCloud(kRawlogDepth, addSeconds(run.start, sc.t), sc.points);
    o->setSensorPose(
        mrpt::poses::CPose3D(sc.origin.x, sc.origin.y, sc.origin.z, sc.yaw, sc.pitch_down, 0));
    entries.push_back(o);
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const auto& a, const auto& b) { return a->timestamp < b->timestamp; });

  std::map<std::string, std::size_t> counts;
  AtomicFile file(path);
  {
    mrpt::io::CFileGZOutputStream out;
    if (!out.open(file.tempPath()))
      throw std::runtime_error("cannot create rawlog '" + file.tempPath() + "'");
    auto arch = mrpt::serialization::archiveFrom(out);
    for (const auto& e : entries) {
      arch << *e;
      ++counts[e->sensorLabel];
    }
    out.close();
  }
  file.commit();
  return counts;
}

}  // namespace cinechaser
