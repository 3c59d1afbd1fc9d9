#pragma once
// The smoother's QP (paper eq. (9)) in the variables x = local coordinates of every Bezier
// control point in its own box frame: the corridor becomes the bounds |x_i| <= h_i.
#include <cinechaser/core/OrientedBox.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace cinechaser {

struct CorridorQp {
  int K = 0;              ///< degree
  int N = 0;              ///< pieces
  int continuity = 2;     ///< highest derivative continuous at inner knots
  int n = 0;              ///< variables, 3 (K+1) N
  std::vector<double> T;  ///< [s] piece durations
  std::vector<OrientedBox> boxes;
  // Objective f(x) = |A x - a|^2 = jerk integral + lambda * viewpoint term; A is block
  // diagonal with `piece_rows` rows per piece (jerk rows first, then 3 viewpoint rows).
  Eigen::MatrixXd A;
  Eigen::VectorXd a;
  int piece_rows = 0;
  int jerk_rows = 0;  ///< jerk rows per piece
  // Equalities C x = d, each row scaled to max |coefficient| = 1; groups: initial state
  // (piece 0), then one per inner knot (pieces k, k+1).
  Eigen::MatrixXd C;
  Eigen::VectorXd d;
  struct Group {
    int row_begin = 0, rows = 0, first_piece = 0, num_pieces = 1;
  };
  std::vector<Group> groups;
  Eigen::VectorXd h;  ///< bounds: |x_i| <= h_i

  int index(int piece, int point, int axis) const { return (piece * (K + 1) + point) * 3 + axis; }
  int blockSize() const { return 3 * (K + 1); }
  /// World-frame control points (3 x (K+1)) of piece k from x.
  Eigen::Matrix3Xd worldControlPoints(const Eigen::VectorXd& x, int piece) const;
};

/// Builds the QP. `viewpoints` has N entries; durations T_k > 0; boxes non-degenerate.
CorridorQp buildCorridorQp(int K, int continuity, double lambda, const std::vector<double>& T,
                           const std::vector<OrientedBox>& boxes, const Eigen::Vector3d& x0,
                           const Eigen::Vector3d& v0, const Eigen::Vector3d& a0,
                           const std::vector<Eigen::Vector3d>& viewpoints);

/// A bound held with equality: x_index = sign * h_index.
struct ActiveBound {
  int index = 0;
  int sign = 1;  ///< +1: upper face, -1: lower face
};

struct QpSolveOptions {
  bool augmented_lagrangian_first = false;  ///< start with the AL loop instead of the active set
  /// Warm-start the dual active set from a guess read off the optimum without bounds
  /// (false: start from that optimum with no bound active).
  bool predict_active_set = true;
  /// Working set to warm-start from (e.g. that of a similar QP solved before); may be empty.
  std::vector<ActiveBound> initial_working_set;
  /// Solve every step of the dual active set with Ceres (false: the steps solve their small
  /// normal equations, and Ceres solves the QP once, at the working set they find).
  bool ceres_every_step = false;
  int max_active_set_iterations = 50;
  int max_al_iterations = 40;
  int max_ceres_iterations = 200;
  double equality_tolerance = 1e-7;
};

struct QpSolution {
  bool solved = false;      ///< x meets the equalities and the bounds (to ~1e-9)
  bool certified = false;   ///< KKT conditions verified (so x is the QP optimum)
  bool infeasible = false;  ///< the dual active set proved that no feasible x exists
  Eigen::VectorXd x;
  int active = 0;
  std::vector<ActiveBound> working_set;  ///< bounds active at x (certified solutions only)
  double stationarity = 0.0;
  int ceres_iterations = 0;
  int outer_iterations = 0;
  bool used_fallback = false;
  std::string message;
};

/// Solves the QP with Ceres: a dual active set over the explicit null space of the
/// equalities finds the working set, Ceres solves the QP with it held, and the KKT conditions
/// certify Ceres' solution; an augmented-Lagrangian loop over bound-constrained Ceres solves
/// is the fallback (or first, with augmented_lagrangian_first), polished by a primal active
/// set and certified the same way.
QpSolution solveCorridorQp(const CorridorQp& qp, const QpSolveOptions& options);

}  // namespace cinechaser
