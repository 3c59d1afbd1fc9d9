#pragma once
#include <mrpt/math/TPoint3D.h>
#include <Eigen/Core>

#include <vector>

namespace cinechaser {

/// Piecewise polynomial x(t) in R^3, one Bezier piece of degree K per interval
/// [t_{k}, t_{k+1}] (paper §V, eq. for x_c(tau), written in Bernstein form).
/// Piece k is x(t) = sum_i P_{k,i} B_{i,K}(s), s = (t - t_k) / (t_{k+1} - t_k).
/// Times are double seconds in the caller's time base (the smoother uses t relative to t_0).
class PiecewisePolynomialTrajectory {
 public:
  PiecewisePolynomialTrajectory() = default;
  /// `knots` t_0 < ... < t_N (finite); control_points[k] is 3 x (K+1) [m], the same K for
  /// every piece, N = control_points.size() >= 1. Throws std::invalid_argument otherwise.
  PiecewisePolynomialTrajectory(std::vector<double> knots,
                                std::vector<Eigen::Matrix3Xd> control_points);

  bool empty() const { return pieces_.empty(); }
  std::size_t numPieces() const { return pieces_.size(); }
  /// Polynomial degree K (the paper's "order"); -1 when empty.
  int degree() const { return empty() ? -1 : static_cast<int>(pieces_.front().cols()) - 1; }
  /// [s] t_0 and t_N; throw std::logic_error when empty.
  double startTime() const;
  double endTime() const;
  const std::vector<double>& knots() const { return knots_; }
  /// [s] duration of piece k.
  double pieceDuration(std::size_t piece) const;
  /// Piece index whose interval holds t (the later piece at an inner knot); t is clamped.
  std::size_t pieceIndex(double t) const;

  /// 3 x (K+1) control points of piece k [m].
  const Eigen::Matrix3Xd& controlPoints(std::size_t piece) const;
  /// 3 x (K+1-order) control points of the order-th derivative of piece k (its hodograph)
  /// [m/s^order]; the derivative lies in their convex hull.
  Eigen::Matrix3Xd hodographControlPoints(std::size_t piece, int order) const;
  /// Upper bound of max_t |x^(order)(t)| over the whole trajectory: the largest norm of a
  /// hodograph control point [m/s^order] (exact at piece ends, conservative inside).
  double hodographBound(int order) const;

  /// order-th derivative at t [m/s^order]; t is clamped into [startTime, endTime], so
  /// outside it the boundary state (including its derivatives) is returned.
  Eigen::Vector3d derivative(double t, int order) const;
  /// Like derivative(), but piece `piece` is used at s in [0,1] (one-sided values at knots).
  Eigen::Vector3d derivativeInPiece(std::size_t piece, double s, int order) const;

  mrpt::math::TPoint3D position(double t) const { return toT(derivative(t, 0)); }
  mrpt::math::TPoint3D velocity(double t) const { return toT(derivative(t, 1)); }
  mrpt::math::TPoint3D acceleration(double t) const { return toT(derivative(t, 2)); }
  mrpt::math::TPoint3D jerk(double t) const { return toT(derivative(t, 3)); }

 private:
  static mrpt::math::TPoint3D toT(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
  std::vector<double> knots_;
  std::vector<Eigen::Matrix3Xd> pieces_;
};

}  // namespace cinechaser
