#pragma once
// Clearance of segments and boxes against the trilinear ESDF phi (Esdf::distance).
#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/world/Esdf.h>

#include <cstddef>

namespace cinechaser {

/// [m] exact minimum of the trilinear phi over the segment a->b: the segment is split at the
/// ESDF's centre planes, phi is one cubic on each piece, and each cubic is minimised exactly.
double segmentMinDistance(const Esdf& esdf, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// Lipschitz constant of the trilinear phi valid along any path on which phi >= `level`:
/// sqrt(3) when level > sqrt(3) * resolution (only all-free cells, whose centre values differ
/// by <= resolution per axis step), else 2 sqrt(3) (a free/occupied step differs by <= 2 res).
double esdfLipschitz(const Esdf& esdf, double level);

/// Counters of how segmentIsClear decided.
struct ClearanceStats {
  std::size_t by_balls = 0;  ///< proven clear by Lipschitz balls
  std::size_t by_exact = 0;  ///< decided by segmentMinDistance
};

/// True when phi >= r on the whole segment. Decided by Lipschitz balls around a few points
/// of the segment (a sufficient condition, see esdfLipschitz) and otherwise exactly.
/// phi_a, phi_b are phi(a), phi(b) (pass NaN to have them computed).
bool segmentIsClear(const Esdf& esdf, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                    double phi_a, double phi_b, ClearanceStats* stats = nullptr);

/// Result of a box certification.
struct BoxClearance {
  bool certified = false;  ///< phi >= level proven on the whole box
  double lower_bound =
      0;               ///< [m] if certified: a proven lower bound of phi over the box (>= level)
  double witness = 0;  ///< [m] if not certified: the smallest phi met at a box point (or the
                       ///< last bound when the evaluation budget ran out or the piece became
                       ///< too small)
  std::size_t evaluations = 0;
};

/// Certifies phi >= level on a box by recursive bisection, within `max_evaluations` phi
/// evaluations. A piece passes with the Lipschitz bound of esdfLipschitz
/// (phi(centre) - L * half_diagonal) or when every ESDF centre value that its axis-aligned hull
/// interpolates is >= level (phi is their convex combination there); a piece smaller than
/// 1e-6 cells that passes neither is not certified (phi touches the level there, e.g. halfway
/// between a free and an occupied centre, and bisecting it further would only spend the budget).
BoxClearance certifyBoxClearance(const Esdf& esdf, const OrientedBox& box, double level,
                                 std::size_t max_evaluations = 50000);

}  // namespace cinechaser
