#pragma once
// Real 3D sensing through the online map: the depth observations of a rawlog (RGB-D range
// images, point clouds) inserted as the drone's own scans.
#include <cinechaser/world/OnlineMap.h>

#include <memory>
#include <string>

namespace mrpt::obs {
class CObservation;
}

namespace cinechaser {

/// The scan of one observation in the world frame (the robot at the origin, the sensor at the
/// observation's sensorPose): a CObservation3DRangeScan's range image unprojected (pixels without
/// a return skipped; every `decimation`-th pixel in each direction), or a CObservationPointCloud's
/// points (its sensor frame). Returns false for any other observation.
bool depthScanOf(const mrpt::obs::CObservation& obs, int decimation, RangeScan& out);

/// Options of mapFromDepthRawlog.
struct DepthRawlogMapOptions {
  double resolution = 0.05;  ///< [m] cell edge of the map
  double max_range = 6.0;    ///< [m] returns farther than this only clear space up to it
  double margin = 0.5;       ///< [m] added around the box of the sensor origins and returns
  int decimation = 1;        ///< [-] range images: every n-th pixel in each direction
};

/// What mapFromDepthRawlog read and built.
struct DepthRawlogMap {
  std::size_t entries = 0;         ///< rawlog entries read
  std::size_t observations = 0;    ///< depth observations inserted
  std::size_t returns = 0;         ///< points inserted
  std::unique_ptr<OnlineMap> map;  ///< on the box of the returns and origins (cut at max_range)
  std::vector<RangeScan> scans;    ///< the scans inserted, in order (world frame)
};

/// Reads a rawlog (RawlogReader) and inserts every depth observation into a new OnlineMap (no
/// prior, no start bubble). Throws InputFileError for an unreadable file, MapLoadError (naming
/// the file) when it holds no depth observation with a return, std::invalid_argument for bad
/// options.
DepthRawlogMap mapFromDepthRawlog(const std::string& path, const DepthRawlogMapOptions& options);

}  // namespace cinechaser
