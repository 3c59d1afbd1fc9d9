#pragma once
#include <mrpt/math/TPoint3D.h>
#include <Eigen/Core>

namespace cinechaser {

/// A box with arbitrary orientation: the set { x : |axes^T (x - center)|_i <= half_extents_i }.
/// Used for the chasing corridor (paper Fig. 6, A_k x <= b_k).
struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();      ///< columns: orthonormal box axes
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  ///< [m] along each axis

  /// The 6 half-spaces A x <= b (rows: +axis_i then -axis_i).
  void halfspaces(Eigen::Matrix<double, 6, 3>& A, Eigen::Matrix<double, 6, 1>& b) const;
  /// Coordinates of x in the box frame.
  Eigen::Vector3d toLocal(const Eigen::Vector3d& x) const {
    return axes.transpose() * (x - center);
  }
  Eigen::Vector3d fromLocal(const Eigen::Vector3d& l) const { return center + axes * l; }
  /// True when x is inside, allowing `tolerance` [m] outside each face.
  bool contains(const Eigen::Vector3d& x, double tolerance = 0.0) const;
  /// The 8 corners.
  void corners(Eigen::Vector3d out[8]) const;
  /// Box of half-width `radius` around segment a->b (axis 0 along the segment,
  /// length/2 + radius along it), as in the paper's corridor (Fig. 6).
  static OrientedBox aroundSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   double radius);
};

inline Eigen::Vector3d toEigen(const mrpt::math::TPoint3D& p) { return {p.x, p.y, p.z}; }
inline mrpt::math::TPoint3D toTPoint(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace cinechaser
