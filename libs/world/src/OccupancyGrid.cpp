#include <cinechaser/world/OccupancyGrid.h>

#include "EsdfTransform.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

GridGeometry GridGeometry::covering(const mrpt::math::TPoint3D& lo, const mrpt::math::TPoint3D& hi,
                                    double resolution, double max_bytes) {
  if (!(resolution > 0) || !std::isfinite(resolution)) {
    std::ostringstream os;
    os << "GridGeometry: resolution must be > 0, got " << resolution;
    throw std::invalid_argument(os.str());
  }
  if (!(hi.x >= lo.x && hi.y >= lo.y && hi.z >= lo.z)) {
    std::ostringstream os;
    os << "GridGeometry: empty or invalid box lo=" << lo.asString() << " hi=" << hi.asString();
    throw std::invalid_argument(os.str());
  }
  const bool finite = std::isfinite(lo.x) && std::isfinite(lo.y) && std::isfinite(lo.z) &&
                      std::isfinite(hi.x) && std::isfinite(hi.y) && std::isfinite(hi.z);
  if (!finite) {
    std::ostringstream os;
    os << "GridGeometry: bounds must be finite, got lo=" << lo.asString()
       << " hi=" << hi.asString();
    throw std::invalid_argument(os.str());
  }
  auto n = [&](double a, double b) {
    return std::max(1.0, std::ceil((b - a) / resolution - 1e-9));
  };
  const double nx = n(lo.x, hi.x), ny = n(lo.y, hi.y), nz = n(lo.z, hi.z);
  const double cells = nx * ny * nz, bytes = cells * kPeakBytesPerCell;
  const bool axis_ok = nx <= kMaxCellsPerAxis && ny <= kMaxCellsPerAxis && nz <= kMaxCellsPerAxis;
  if (!axis_ok || !(bytes <= max_bytes)) {
    std::ostringstream os;
    os.precision(4);
    os << "grid of " << nx << " x " << ny << " x " << nz << " = " << cells << " cells at "
       << resolution << " m over (" << lo.x << ", " << lo.y << ", " << lo.z << ") .. (" << hi.x
       << ", " << hi.y << ", " << hi.z << ") would take " << bytes / 1e9 << " GB ("
       << kPeakBytesPerCell << " B per cell)";
    if (!axis_ok)
      os << ", more than " << kMaxCellsPerAxis << " cells along an axis";
    else
      os << ", more than the memory budget of " << max_bytes / 1e9 << " GB";
    throw std::invalid_argument(os.str());
  }
  GridGeometry g;
  g.min = lo;
  g.resolution = resolution;
  g.nx = static_cast<int>(nx);
  g.ny = static_cast<int>(ny);
  g.nz = static_cast<int>(nz);
  return g;
}

OccupancyGrid::OccupancyGrid(const GridGeometry& geometry, Cell init) : geom_(geometry) {
  esdf_detail::resizeHuge(cells_, geometry.size());
  if (init != 0) std::fill(cells_.begin(), cells_.end(), static_cast<std::uint8_t>(init));
}

OccupancyGrid::Cell OccupancyGrid::cellAt(const mrpt::math::TPoint3D& p, Cell outside) const {
  const auto c = geom_.cellOf(p);
  if (!geom_.validCell(c[0], c[1], c[2])) return outside;
  return cell(c[0], c[1], c[2]);
}

std::size_t OccupancyGrid::countOccupied() const {
  return static_cast<std::size_t>(std::count(cells_.begin(), cells_.end(), kOccupied));
}

}  // namespace cinechaser
