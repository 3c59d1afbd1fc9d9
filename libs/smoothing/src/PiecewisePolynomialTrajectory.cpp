#include <cinechaser/smoothing/PiecewisePolynomialTrajectory.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "Bernstein.h"

namespace cinechaser {

PiecewisePolynomialTrajectory::PiecewisePolynomialTrajectory(
    std::vector<double> knots, std::vector<Eigen::Matrix3Xd> control_points)
    : knots_(std::move(knots)), pieces_(std::move(control_points)) {
  std::ostringstream os;
  if (pieces_.empty() || knots_.size() != pieces_.size() + 1) {
    os << "PiecewisePolynomialTrajectory: need N >= 1 pieces and N+1 knots, got " << pieces_.size()
       << " pieces and " << knots_.size() << " knots";
    throw std::invalid_argument(os.str());
  }
  for (std::size_t i = 0; i < knots_.size(); ++i) {
    if (!std::isfinite(knots_[i]) || (i > 0 && !(knots_[i] > knots_[i - 1]))) {
      os << "PiecewisePolynomialTrajectory: knots must be finite and strictly increasing; t[" << i
         << "]=" << knots_[i];
      throw std::invalid_argument(os.str());
    }
  }
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    if (pieces_[k].cols() != pieces_.front().cols() || pieces_[k].cols() < 1 ||
        !pieces_[k].allFinite()) {
      os << "PiecewisePolynomialTrajectory: piece " << k << " has " << pieces_[k].cols()
         << " control points (piece 0 has " << pieces_.front().cols()
         << "); all pieces need the same count >= 1 of finite points";
      throw std::invalid_argument(os.str());
    }
  }
}

double PiecewisePolynomialTrajectory::startTime() const {
  if (empty()) throw std::logic_error("PiecewisePolynomialTrajectory: empty");
  return knots_.front();
}

double PiecewisePolynomialTrajectory::endTime() const {
  if (empty()) throw std::logic_error("PiecewisePolynomialTrajectory: empty");
  return knots_.back();
}

double PiecewisePolynomialTrajectory::pieceDuration(std::size_t piece) const {
  controlPoints(piece);  // range check
  return knots_[piece + 1] - knots_[piece];
}

std::size_t PiecewisePolynomialTrajectory::pieceIndex(double t) const {
  if (empty()) throw std::logic_error("PiecewisePolynomialTrajectory: empty");
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t);
  const auto i = static_cast<std::ptrdiff_t>(it - knots_.begin()) - 1;
  return static_cast<std::size_t>(
      std::clamp<std::ptrdiff_t>(i, 0, static_cast<std::ptrdiff_t>(pieces_.size()) - 1));
}

const Eigen::Matrix3Xd& PiecewisePolynomialTrajectory::controlPoints(std::size_t piece) const {
  if (piece >= pieces_.size()) {
    std::ostringstream os;
    os << "PiecewisePolynomialTrajectory: piece " << piece << " out of range (" << pieces_.size()
       << " pieces)";
    throw std::out_of_range(os.str());
  }
  return pieces_[piece];
}

Eigen::Matrix3Xd PiecewisePolynomialTrajectory::hodographControlPoints(std::size_t piece,
                                                                       int order) const {
  const Eigen::Matrix3Xd& P = controlPoints(piece);
  const int K = static_cast<int>(P.cols()) - 1;
  if (order < 0) throw std::invalid_argument("PiecewisePolynomialTrajectory: negative order");
  if (order > K) return Eigen::Matrix3Xd::Zero(3, 1);
  const double T = pieceDuration(piece);
  const double scale = bernstein::fallingFactorial(K, order) / std::pow(T, order);
  return scale * (P * bernstein::differenceMatrix(K, order).transpose());
}

double PiecewisePolynomialTrajectory::hodographBound(int order) const {
  double m = 0.0;
  for (std::size_t k = 0; k < pieces_.size(); ++k)
    m = std::max(m, hodographControlPoints(k, order).colwise().norm().maxCoeff());
  return m;
}

namespace {

/// order-th forward differences of the columns of w, then de Casteljau at u (in place).
template <typename Buffer>
Eigen::Vector3d differenceAndEvaluate(Buffer& w, int order, double u) {
  const Eigen::Index K = w.cols() - 1;
  for (int j = 0; j < order; ++j)
    for (Eigen::Index i = 0; i < K - j; ++i) w.col(i) = w.col(i + 1) - w.col(i);
  for (Eigen::Index r = K - order; r > 0; --r)
    for (Eigen::Index i = 0; i < r; ++i) w.col(i) = (1.0 - u) * w.col(i) + u * w.col(i + 1);
  return w.col(0);
}

}  // namespace

Eigen::Vector3d PiecewisePolynomialTrajectory::derivativeInPiece(std::size_t piece, double s,
                                                                 int order) const {
  const Eigen::Matrix3Xd& P = controlPoints(piece);
  const auto K = static_cast<int>(P.cols()) - 1;
  if (order < 0) throw std::invalid_argument("PiecewisePolynomialTrajectory: negative order");
  if (order > K) return Eigen::Vector3d::Zero();
  const double u = std::clamp(s, 0.0, 1.0);
  constexpr int kStackPoints = 16;  // no heap allocation up to degree 15
  Eigen::Vector3d d;
  if (P.cols() <= kStackPoints) {
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kStackPoints> w = P;
    d = differenceAndEvaluate(w, order, u);
  } else {
    Eigen::Matrix3Xd w = P;
    d = differenceAndEvaluate(w, order, u);
  }
  return bernstein::fallingFactorial(K, order) / std::pow(pieceDuration(piece), order) * d;
}

Eigen::Vector3d PiecewisePolynomialTrajectory::derivative(double t, int order) const {
  const std::size_t k = pieceIndex(t);
  const double s = (t - knots_[k]) / (knots_[k + 1] - knots_[k]);
  return derivativeInPiece(k, s, order);
}

}  // namespace cinechaser
