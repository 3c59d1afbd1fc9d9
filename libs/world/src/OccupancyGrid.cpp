#include <cinechaser/world/OccupancyGrid.h>

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

GridGeometry GridGeometry::covering(const mrpt::math::TPoint3D& lo, const mrpt::math::TPoint3D& hi,
                                    double resolution) {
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
  GridGeometry g;
  g.min = lo;
  g.resolution = resolution;
  auto n = [&](double a, double b) {
    return std::max(1, static_cast<int>(std::ceil((b - a) / resolution - 1e-9)));
  };
  g.nx = n(lo.x, hi.x);
  g.ny = n(lo.y, hi.y);
  g.nz = n(lo.z, hi.z);
  return g;
}

OccupancyGrid::OccupancyGrid(const GridGeometry& geometry, Cell init)
    : geom_(geometry), cells_(geometry.size(), init) {}

OccupancyGrid::Cell OccupancyGrid::cellAt(const mrpt::math::TPoint3D& p, Cell outside) const {
  const auto c = geom_.cellOf(p);
  if (!geom_.validCell(c[0], c[1], c[2])) return outside;
  return cell(c[0], c[1], c[2]);
}

std::size_t OccupancyGrid::countOccupied() const {
  return static_cast<std::size_t>(std::count(cells_.begin(), cells_.end(), kOccupied));
}

}  // namespace cinechaser
