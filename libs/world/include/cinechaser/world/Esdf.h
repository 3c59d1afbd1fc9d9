#pragma once
#include <cinechaser/world/OccupancyGrid.h>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace cinechaser {

/// Scalar part of a number type: the value itself for float/double, `.a` for ceres::Jet
/// (so the ESDF templates need no Ceres header).
template <typename T>
struct ScalarPart {
  static double get(const T& v) { return static_cast<double>(v.a); }
};
template <>
struct ScalarPart<double> {
  static double get(double v) { return v; }
};
template <>
struct ScalarPart<float> {
  static double get(float v) { return v; }
};

/// Options of the Euclidean signed distance field.
struct EsdfOptions {
  double max_distance = 50.0;  ///< [m] phi is capped at this value (also the value of an
                               ///< obstacle-free grid), and -phi too unless max_inside_distance
                               ///< is set
  int threads = 0;  ///< [-] worker threads of the build (0: one per hardware core); results are
                    ///< identical for any count
  double max_inside_distance = 0.0;  ///< [m] cap of the inside: -phi of an occupied cell is capped
                                     ///< at this value (0: max_distance). A field whose readers
                                     ///< need only phi's sign and its small negative values inside
                                     ///< obstacles builds and updates faster with a small one
  /// [m] the cap of the inside in effect (max_inside_distance, or max_distance for 0).
  double insideCap() const { return max_inside_distance > 0 ? max_inside_distance : max_distance; }
};

/// Euclidean signed distance field phi on a dense voxel grid (paper's phi(x)).
///
/// At voxel centres it is exact: for a free (or unknown) cell, +the Euclidean distance
/// from its centre to the nearest occupied cell centre; for an occupied cell, -the
/// distance to the nearest non-occupied cell centre (DynamicEDT3D's convention for free
/// cells; 0 < phi on free cells, phi < 0 inside obstacles), capped at max_distance on free
/// cells and at EsdfOptions::insideCap() inside. Built by a separable exact EDT
/// (Felzenszwalb & Huttenlocher), O(number of cells).
///
/// Between centres, phi is the trilinear interpolation of the centre values (continuous,
/// with an analytic gradient). Outside the box of centres the query point is clamped to
/// it, i.e. the field is extended by its face values (gradient 0 across the face).
class Esdf {
 public:
  Esdf() = default;
  static Esdf compute(const OccupancyGrid& grid, const EsdfOptions& options = {});

  const GridGeometry& geometry() const { return geom_; }
  bool empty() const { return geom_.empty(); }
  /// True when p lies inside the grid's box.
  bool contains(const mrpt::math::TPoint3D& p) const { return geom_.contains(p); }

  /// [m] exact value at a cell centre.
  float cellDistance(int i, int j, int k) const { return dist_[geom_.index(i, j, k)]; }
  float cellDistanceAtIndex(std::size_t idx) const { return dist_[idx]; }
  /// [m] value of the cell containing p (piecewise constant; clamped outside the grid).
  double nearestCellDistance(const mrpt::math::TPoint3D& p) const;
  const std::vector<float>& data() const { return dist_; }

  /// [m] trilinear phi(p).
  double distance(const mrpt::math::TPoint3D& p) const {
    const double q[3] = {p.x, p.y, p.z};
    return distance<double>(q);
  }
  /// [m] trilinear phi(p) and its exact gradient (of the interpolant).
  double distanceAndGradient(const mrpt::math::TPoint3D& p, Eigen::Vector3d* gradient) const;

  /// Trilinear phi at p for any number type (double or ceres::Jet).
  template <typename T>
  T distance(const T p[3]) const;

 private:
  friend class IncrementalEsdf;  // updates dist_ in place
  /// compute(), optionally keeping the squared fields after passes 1, 2 and 3.
  static Esdf build(const OccupancyGrid& grid, const EsdfOptions& options,
                    std::vector<std::int32_t>* after_row, std::vector<std::int32_t>* after_column,
                    std::vector<std::int32_t>* squared);
  GridGeometry geom_;
  std::vector<float> dist_;
};

template <typename T>
T Esdf::distance(const T p[3]) const {
  const double r = geom_.resolution;
  const double mins[3] = {geom_.min.x, geom_.min.y, geom_.min.z};
  const int n[3] = {geom_.nx, geom_.ny, geom_.nz};
  int i0[3], i1[3];
  T t[3];
  for (int a = 0; a < 3; ++a) {
    const T u = (p[a] - T(mins[a])) / T(r) - T(0.5);
    const double us = ScalarPart<T>::get(u);
    if (n[a] <= 1 || !(us > 0.0)) {  // also catches NaN
      i0[a] = 0;
      i1[a] = n[a] > 1 ? 1 : 0;
      t[a] = T(0.0);
    } else if (us >= n[a] - 1) {
      i0[a] = n[a] - 2;
      i1[a] = n[a] - 1;
      t[a] = T(1.0);
    } else {
      i0[a] = static_cast<int>(std::floor(us));
      i1[a] = i0[a] + 1;
      t[a] = u - T(static_cast<double>(i0[a]));
    }
  }
  auto v = [&](int i, int j, int k) { return T(static_cast<double>(dist_[geom_.index(i, j, k)])); };
  const T c00 = v(i0[0], i0[1], i0[2]) * (T(1.0) - t[0]) + v(i1[0], i0[1], i0[2]) * t[0];
  const T c10 = v(i0[0], i1[1], i0[2]) * (T(1.0) - t[0]) + v(i1[0], i1[1], i0[2]) * t[0];
  const T c01 = v(i0[0], i0[1], i1[2]) * (T(1.0) - t[0]) + v(i1[0], i0[1], i1[2]) * t[0];
  const T c11 = v(i0[0], i1[1], i1[2]) * (T(1.0) - t[0]) + v(i1[0], i1[1], i1[2]) * t[0];
  const T c0 = c00 * (T(1.0) - t[1]) + c10 * t[1];
  const T c1 = c01 * (T(1.0) - t[1]) + c11 * t[1];
  return c0 * (T(1.0) - t[2]) + c1 * t[2];
}

}  // namespace cinechaser
