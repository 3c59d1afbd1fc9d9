#pragma once
#include <mrpt/math/TPoint3D.h>
#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace cinechaser {

/// A regular axis-aligned voxel grid: cell (i,j,k) covers
/// [min + (i,j,k)*resolution, min + (i+1,j+1,k+1)*resolution); its centre is at
/// min + (i+0.5, j+0.5, k+0.5)*resolution. Linear index i + nx*(j + ny*k).
struct GridGeometry {
  mrpt::math::TPoint3D min{0, 0, 0};  ///< [m] corner of cell (0,0,0)
  double resolution = 0.1;            ///< [m] cell edge
  int nx = 0, ny = 0, nz = 0;         ///< cells per axis

  /// [B] memory per cell of a grid at the peak of its distance field's computation, an upper
  /// bound: the occupancy (1 B), the field (4 B) and the squared field (4 B) make 9 B; the
  /// budget keeps the 13 B of the earlier build that held two squared transforms.
  static constexpr double kPeakBytesPerCell = 13;
  /// Most cells along one axis (squared distances in cells must fit the ESDF's int32).
  static constexpr int kMaxCellsPerAxis = 20000;

  /// Smallest grid of `resolution` whose cells cover [lo, hi]; lo is kept as `min`. Sizes are
  /// computed in floating point first: throws std::invalid_argument (naming the grid size and
  /// the bytes) for non-finite bounds, more than kMaxCellsPerAxis cells on an axis, or more
  /// than `max_bytes` at kPeakBytesPerCell.
  static GridGeometry covering(const mrpt::math::TPoint3D& lo, const mrpt::math::TPoint3D& hi,
                               double resolution,
                               double max_bytes = std::numeric_limits<double>::infinity());

  std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  bool empty() const { return size() == 0; }
  mrpt::math::TPoint3D max() const {
    return {min.x + nx * resolution, min.y + ny * resolution, min.z + nz * resolution};
  }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(nx) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k);
  }
  bool validCell(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz;
  }
  mrpt::math::TPoint3D cellCenter(int i, int j, int k) const {
    return {min.x + (i + 0.5) * resolution, min.y + (j + 0.5) * resolution,
            min.z + (k + 0.5) * resolution};
  }
  /// Cell containing p (may be outside the grid; check with validCell()). Far-away and
  /// non-finite coordinates give an invalid cell, never an overflowed int.
  std::array<int, 3> cellOf(const mrpt::math::TPoint3D& p) const {
    return {cellIndex(p.x, min.x), cellIndex(p.y, min.y), cellIndex(p.z, min.z)};
  }
  /// The index along one axis, clamped to [-1, kMaxCellsPerAxis] (NaN: -1).
  int cellIndex(double v, double lo) const {
    const double c = std::floor((v - lo) / resolution);
    if (!(c >= -1)) return -1;
    return c > kMaxCellsPerAxis ? kMaxCellsPerAxis : static_cast<int>(c);
  }
  /// True when p lies inside the grid's box (closed).
  bool contains(const mrpt::math::TPoint3D& p) const {
    const auto M = max();
    return p.x >= min.x && p.y >= min.y && p.z >= min.z && p.x <= M.x && p.y <= M.y && p.z <= M.z;
  }
};

}  // namespace cinechaser
