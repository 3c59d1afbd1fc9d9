#pragma once
// The output rawlog of a run: standard MRPT observation classes only (observations format,
// gzip), so RawLogViewer and `rawlog-edit --info` open it. Labels and classes: doc/io.md.
#include <cinechaser/simulation/RunRecord.h>

#include <cstddef>
#include <map>
#include <string>

namespace cinechaser {

/// Sensor labels used in the output rawlog.
inline constexpr const char* kRawlogTargetObservation =
    "target_observation";                                          ///< CObservationRobotPose
inline constexpr const char* kRawlogTargetTruth = "target_truth";  ///< CObservationRobotPose
inline constexpr const char* kRawlogDrone = "drone";  ///< CObservationRobotPose (with yaw)
inline constexpr const char* kRawlogPlan = "plan";    ///< CObservationPointCloud, one per replan
inline constexpr const char* kRawlogViewpoints =
    "plan_viewpoints";                                          ///< CObservationPointCloud (if any)
inline constexpr const char* kRawlogPrediction = "prediction";  ///< CObservationPointCloud (if any)
/// CObservationPointCloud per depth scan ([mapping] mode = online): the returns in the sensor
/// frame, sensorPose the sensor's pose in the world frame.
inline constexpr const char* kRawlogDepth = "depth";

/// Writes `run` to `path` (gzip rawlog, observations format) atomically, entries sorted by
/// timestamp (stable): run.observations as "target_observation" at their own stamps; per sample
/// "target_truth" and "drone" (pose x,y,z,yaw) at run.start + t; per replan a "plan" point
/// cloud of the sampled planned path (possibly empty) at run.start + t, plus "plan_viewpoints"
/// and "prediction" clouds when those are non-empty; per depth scan a "depth" cloud at
/// run.start + t. Returns the number of entries per label.
/// Throws std::runtime_error if the file cannot be written.
std::map<std::string, std::size_t> writeRunRawlog(const std::string& path, const RunRecord& run);

}  // namespace cinechaser
