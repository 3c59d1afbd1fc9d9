#include <cinechaser/core/OrientedBox.h>

#include <Eigen/Geometry>
#include <cmath>

namespace cinechaser {

void OrientedBox::halfspaces(Eigen::Matrix<double, 6, 3>& A, Eigen::Matrix<double, 6, 1>& b) const {
  const Eigen::Vector3d c = axes.transpose() * center;
  for (int i = 0; i < 3; ++i) {
    A.row(i) = axes.col(i).transpose();
    b(i) = c(i) + half_extents(i);
    A.row(3 + i) = -axes.col(i).transpose();
    b(3 + i) = -c(i) + half_extents(i);
  }
}

bool OrientedBox::contains(const Eigen::Vector3d& x, double tolerance) const {
  const Eigen::Vector3d l = toLocal(x);
  for (int i = 0; i < 3; ++i)
    if (std::abs(l(i)) > half_extents(i) + tolerance) return false;
  return true;
}

void OrientedBox::corners(Eigen::Vector3d out[8]) const {
  for (int m = 0; m < 8; ++m) {
    Eigen::Vector3d l;
    for (int i = 0; i < 3; ++i) l(i) = ((m >> i) & 1) ? half_extents(i) : -half_extents(i);
    out[m] = fromLocal(l);
  }
}

OrientedBox OrientedBox::aroundSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       double radius) {
  OrientedBox box;
  box.center = 0.5 * (a + b);
  const Eigen::Vector3d d = b - a;
  const double len = d.norm();
  Eigen::Vector3d e0 = len > 1e-12 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitX();
  // Second axis: horizontal and perpendicular to e0 when possible (keeps boxes upright).
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().cross(e0);
  if (e1.norm() < 1e-6) e1 = Eigen::Vector3d::UnitY().cross(e0);
  e1.normalize();
  const Eigen::Vector3d e2 = e0.cross(e1);
  box.axes.col(0) = e0;
  box.axes.col(1) = e1;
  box.axes.col(2) = e2;
  box.half_extents = Eigen::Vector3d(0.5 * len + radius, radius, radius);
  return box;
}

}  // namespace cinechaser
