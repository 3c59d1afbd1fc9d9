#pragma once
// Readers of recorded target trajectories. Every reader returns the positions in time order
// (strictly increasing stamps, finite coordinates, at least one point) or throws
// InputFileError naming the file, the line or rawlog entry, and the problem.
#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/io/InputFileError.h>

#include <string>

namespace cinechaser {

/// CSV with a header row naming at least the columns `t,x,y,z` (exact, case-sensitive names;
/// other columns are allowed in any order and ignored). t [s] is passed to
/// timestampFromSeconds; x, y, z in metres. Blank lines and lines starting with '#' are
/// skipped; fields may be double-quoted. Errors: missing file, duplicate or missing column,
/// wrong field count, empty or non-numeric field, NaN/Inf, time not after the previous one,
/// no data rows.
TimedPoints readTrajectoryCsv(const std::string& path);

/// An MRPT CPose3DInterpolator text file ("t x y z yaw pitch roll" per line, t in seconds
/// since the epoch), via CPose3DInterpolator::loadFromTextFile. Only the position is kept.
/// Errors: missing or empty file, a file MRPT cannot parse, non-finite values.
TimedPoints readTrajectoryPoseInterpolator(const std::string& path);

/// The mean positions of the CObservationRobotPose observations whose sensorLabel is
/// `sensor_label`, in a rawlog of either format (observations inside sensory frames count).
/// Errors: see RawlogReader, plus no matching observation (the message lists the labels of
/// the CObservationRobotPose found), a non-finite pose, or a stamp not after the previous one.
TimedPoints readTrajectoryRawlog(const std::string& path, const std::string& sensor_label);

/// Dispatch on the file name: ".csv" -> CSV, ".rawlog" / ".rawlog.gz" -> rawlog with
/// `rawlog_sensor_label`, anything else -> CPose3DInterpolator text.
TimedPoints readTrajectoryFile(const std::string& path, const std::string& rawlog_sensor_label);

}  // namespace cinechaser
