#include "CorridorQp.h"

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <sstream>

#include "Bernstein.h"
#include "LinearCostFunction.h"

namespace cinechaser {
namespace {

constexpr double kPrimalTol = 1e-9;        // [m] bound excess that counts as a violation
constexpr double kDualTolRel = 1e-9;       // multiplier sign tolerance, relative to |gradient|
constexpr double kConstantRowTol = 1e-12;  // a Z row this small: coordinate fixed by equalities
constexpr double kRankTol = 1e-10;         // relative pivot threshold of the rank decisions
constexpr double kNearBound = 1e-6;        // [m] AL coordinates this close to a face start active
constexpr int kDenseLimit = 200;           // variables up to which Ceres uses a dense solver
constexpr double kUndampedRadius = 1e32;   // LM radius whose damping 1/radius is negligible

struct NullSpace {
  Eigen::MatrixXd Z;           // n x nz, basis of {x : C x = 0}; rows of free coordinates: unit
  Eigen::VectorXd xp;          // C xp = d, zero on the free coordinates
  std::vector<int> free;       // z_j is coordinate free[j] of x
  std::vector<int> dependent;  // the other coordinates, fixed by z through the rows ZD of Z
  Eigen::MatrixXd ZD;
  std::vector<char> constant;  // coordinate fixed by the equalities alone
};

/// Explicit null space: the equalities fix the first control points of each piece (piece 1:
/// P_0..P_2 from x0, v0, a0; piece k+1: P_0..P_c from the last c+1 of piece k), so those
/// coordinates are eliminated and the others are z. Group by group (each group's rows fix
/// the start of its last piece, from coordinates that are free or fixed by an earlier group),
/// x_own = C_own^-1 (d_g - C_rest x_rest): a forward block substitution whose diagonal blocks
/// (a rotation times a triangular difference matrix) are invertible; it is checked all the same.
bool computeNullSpace(const CorridorQp& qp, NullSpace& ns, std::string& why) {
  const int n = qp.n, B = qp.blockSize();
  std::vector<char> dependent(static_cast<std::size_t>(n), 0);
  for (const auto& g : qp.groups) {
    const int own = qp.index(g.first_piece + g.num_pieces - 1, 0, 0);
    for (int i = own; i < own + g.rows; ++i) dependent[static_cast<std::size_t>(i)] = 1;
  }
  std::vector<int> zindex(static_cast<std::size_t>(n), -1);
  ns.free.clear();
  for (int i = 0; i < n; ++i) {
    if (dependent[static_cast<std::size_t>(i)]) continue;
    zindex[static_cast<std::size_t>(i)] = static_cast<int>(ns.free.size());
    ns.free.push_back(i);
  }
  const auto nz = static_cast<Eigen::Index>(ns.free.size());
  if (n - nz != qp.C.rows()) {
    std::ostringstream os;
    os << "equality system: " << qp.C.rows() << " rows for " << n - nz << " eliminated coordinates";
    why = os.str();
    return false;
  }
  ns.xp = Eigen::VectorXd::Zero(n);
  ns.Z = Eigen::MatrixXd::Zero(n, nz);
  std::vector<std::pair<Eigen::Index, Eigen::Index>> range(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < nz; ++j) ns.Z(ns.free[static_cast<std::size_t>(j)], j) = 1.0;
  for (const auto& g : qp.groups) {
    const int col0 = g.first_piece * B, own = qp.index(g.first_piece + g.num_pieces - 1, 0, 0);
    const auto Cg = qp.C.block(g.row_begin, col0, g.rows, g.num_pieces * B);
    // Z rows of the group's own coordinates are nonzero in the columns [lo, hi) only.
    Eigen::Index lo = nz, hi = 0;
    for (int c = 0; c < g.num_pieces * B; ++c) {
      const int i = col0 + c;
      if ((i >= own && i < own + g.rows) || Cg.col(c).cwiseAbs().maxCoeff() == 0.0) continue;
      const int j = zindex[static_cast<std::size_t>(i)];
      const auto& r = j >= 0 ? std::pair<Eigen::Index, Eigen::Index>{j, j + 1}
                             : range[static_cast<std::size_t>(i)];
      lo = std::min(lo, r.first);
      hi = std::max(hi, r.second);
    }
    hi = std::max(hi, lo);
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(g.rows, hi - lo);
    Eigen::VectorXd rhs = qp.d.segment(g.row_begin, g.rows);
    for (int c = 0; c < g.num_pieces * B; ++c) {
      const int i = col0 + c;
      if ((i >= own && i < own + g.rows) || Cg.col(c).cwiseAbs().maxCoeff() == 0.0) continue;
      const auto col = Cg.col(c);
      const int j = zindex[static_cast<std::size_t>(i)];
      if (j >= 0) {
        T.col(j - lo) += col;
      } else {  // fixed by an earlier group
        T.noalias() += col * ns.Z.row(i).segment(lo, hi - lo);
        rhs -= ns.xp(i) * col;
      }
    }
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Cg.middleCols(own - col0, g.rows));
    const Eigen::VectorXd pivots = lu.matrixLU().diagonal().cwiseAbs();
    if (!(pivots.minCoeff() > kRankTol * pivots.maxCoeff())) {
      std::ostringstream os;
      os << "equality rows " << g.row_begin << ".." << g.row_begin + g.rows - 1
         << " are singular on the coordinates they fix (LU pivots " << pivots.minCoeff() << " to "
         << pivots.maxCoeff() << ")";
      why = os.str();
      return false;
    }
    ns.Z.block(own, lo, g.rows, hi - lo) = -lu.solve(T);
    for (int i = own; i < own + g.rows; ++i) range[static_cast<std::size_t>(i)] = {lo, hi};
    ns.xp.segment(own, g.rows) = lu.solve(rhs);
  }
  ns.dependent.clear();
  for (int i = 0; i < n; ++i)
    if (dependent[static_cast<std::size_t>(i)]) ns.dependent.push_back(i);
  ns.ZD.resize(static_cast<Eigen::Index>(ns.dependent.size()), nz);
  for (std::size_t r = 0; r < ns.dependent.size(); ++r)
    ns.ZD.row(static_cast<Eigen::Index>(r)) = ns.Z.row(ns.dependent[r]);
  ns.constant.assign(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i)
    ns.constant[static_cast<std::size_t>(i)] = dependent[static_cast<std::size_t>(i)] &&
                                               ns.Z.row(i).cwiseAbs().maxCoeff() < kConstantRowTol;
  return true;
}

/// The coordinates z of a point x that meets the equalities.
Eigen::VectorXd coordinates(const NullSpace& ns, const Eigen::VectorXd& x) {
  Eigen::VectorXd z(static_cast<Eigen::Index>(ns.free.size()));
  for (std::size_t j = 0; j < ns.free.size(); ++j) z(static_cast<Eigen::Index>(j)) = x(ns.free[j]);
  return z;
}

/// x += Z y (Z's rows of free coordinates are unit rows).
void addInZ(const NullSpace& ns, const Eigen::VectorXd& y, Eigen::VectorXd& x) {
  for (std::size_t j = 0; j < ns.free.size(); ++j) x(ns.free[j]) += y(static_cast<Eigen::Index>(j));
  const Eigen::VectorXd yd = ns.ZD * y;
  for (std::size_t r = 0; r < ns.dependent.size(); ++r)
    x(ns.dependent[r]) += yd(static_cast<Eigen::Index>(r));
}

/// Z^T g.
Eigen::VectorXd reducedGradient(const NullSpace& ns, const Eigen::VectorXd& g) {
  Eigen::VectorXd gd(static_cast<Eigen::Index>(ns.dependent.size()));
  for (std::size_t r = 0; r < ns.dependent.size(); ++r)
    gd(static_cast<Eigen::Index>(r)) = g(ns.dependent[r]);
  Eigen::VectorXd out = coordinates(ns, g);
  out.noalias() += ns.ZD.transpose() * gd;
  return out;
}

ceres::Solver::Options ceresOptions(int max_iterations, bool dense) {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = dense ? ceres::DENSE_NORMAL_CHOLESKY : ceres::SPARSE_NORMAL_CHOLESKY;
  // The problems are linear least squares: start with a (nearly) undamped Gauss-Newton step.
  o.initial_trust_region_radius = 1e12;
  o.max_trust_region_radius = 1e16;
  o.function_tolerance = 1e-13;
  o.gradient_tolerance = 1e-15;
  o.parameter_tolerance = 1e-13;
  o.max_num_iterations = max_iterations;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.num_threads = 1;
  o.jacobi_scaling = false;
  return o;
}

int countIterations(const ceres::Solver::Summary& s) {
  return s.num_successful_steps + s.num_unsuccessful_steps;
}

/// min_w |J w - rhs|^2 with Ceres; returns false if Ceres reports an unusable solution.
/// The problem is linear, so one undamped Gauss-Newton step from w = 0 is its solution: Ceres
/// takes that one step (an exact Cholesky solve of the normal equations) and stops.
bool solveLinearLeastSquares(const Eigen::MatrixXd& J, const Eigen::VectorXd& rhs,
                             Eigen::VectorXd& w, int& iterations) {
  w = Eigen::VectorXd::Zero(J.cols());
  if (J.cols() == 0) return true;
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.disable_all_safety_checks = true;
  ceres::Problem problem(po);
  LinearCostFunction cost({LinearCostFunction::Jacobian(J)}, rhs);
  problem.AddResidualBlock(&cost, nullptr, w.data());
  ceres::Solver::Options options = ceresOptions(1, true);
  options.initial_trust_region_radius = options.max_trust_region_radius = kUndampedRadius;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  iterations += countIterations(summary);
  return summary.IsSolutionUsable() && w.allFinite();
}

using Bound = ActiveBound;

/// Equality-constrained subproblem: the QP with the bounds in W held as equalities.
struct Eqp {
  bool ok = false;
  Eigen::VectorXd x;
  Eigen::VectorXd nu;         // multiplier of each bound in W (KKT sign: sign * nu >= 0)
  double stationarity = 0.0;  // max |reduced gradient|
  double gradient_scale = 1.0;
  std::string why;
};

/// The objective in z, |A (x_p + Z z) - a|^2 = |R z + c|^2 + const with A Z = Q [R; 0], and
/// what every subproblem shares: the optimum without bounds x0 = x_p + Z z0 (solved by Ceres)
/// and the rows of G = Z R^-1, so that the optimum with the bounds W held is
/// x0 + Z R^-1 G_W^T lambda.
struct ReducedObjective {
  Eigen::MatrixXd R;                    // nz x nz, upper triangular
  Eigen::VectorXd c;                    // nz
  Eigen::VectorXd x0;                   // optimum without bounds
  std::vector<Eigen::VectorXd> g_rows;  // row i of G (transposed), formed when bound i is used
  const Eigen::VectorXd& gRow(const NullSpace& ns, int i) {
    auto& g = g_rows[static_cast<std::size_t>(i)];
    if (g.size() == 0)
      g = R.transpose().triangularView<Eigen::Lower>().solve(ns.Z.row(i).transpose());
    return g;
  }
};

bool reduceObjective(const CorridorQp& qp, const NullSpace& ns, ReducedObjective& ro,
                     std::string& why) {
  const auto nz = ns.Z.cols();
  const int B = qp.blockSize(), P = qp.piece_rows;
  // H = (A Z)^T (A Z) = R^T R and R^T c = (A Z)^T (A x_p - a), piece by piece: A is block
  // diagonal and the Z rows of piece k vanish outside the columns [lo, hi) (z is ordered by
  // piece, and a piece's eliminated coordinates depend on earlier pieces only).
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nz, nz);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nz);
  for (int k = 0; k < qp.N; ++k) {
    const auto Zk = ns.Z.middleRows(k * B, B);
    Eigen::Index lo = nz, hi = 0;
    for (Eigen::Index j = 0; j < nz; ++j)
      if (Zk.col(j).cwiseAbs().maxCoeff() != 0.0) {
        lo = std::min(lo, j);
        hi = j + 1;
      }
    if (hi <= lo) continue;
    const auto Ak = qp.A.block(k * P, k * B, P, B);
    const Eigen::MatrixXd AZk = Ak * Zk.middleCols(lo, hi - lo);
    const Eigen::VectorXd ck = Ak * ns.xp.segment(k * B, B) - qp.a.segment(k * P, P);
    H.block(lo, lo, hi - lo, hi - lo).selfadjointView<Eigen::Lower>().rankUpdate(AZk.transpose());
    b.segment(lo, hi - lo).noalias() += AZk.transpose() * ck;
  }
  const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(H);
  if (llt.info() != Eigen::Success) {
    why = "objective is not strictly convex in the free coordinates";
    return false;
  }
  ro.R = llt.matrixU();
  const Eigen::VectorXd diag = ro.R.diagonal().cwiseAbs();
  if (nz > 0 && !(diag.minCoeff() > kRankTol * diag.maxCoeff())) {
    why = "objective is not strictly convex in the free coordinates";
    return false;
  }
  ro.c = ro.R.transpose().triangularView<Eigen::Lower>().solve(b);
  // The optimum without bounds, z0 = -R^-1 c, is the base point of the active-set steps;
  // Ceres solves the QP at the final working set (solveEqp with SubproblemSolver::kCeres).
  const Eigen::VectorXd z0 = -(ro.R.triangularView<Eigen::Upper>().solve(ro.c));
  ro.x0 = ns.xp + ns.Z * z0;
  ro.g_rows.assign(static_cast<std::size_t>(qp.n), Eigen::VectorXd());
  return true;
}

/// Who solves a subproblem's least-squares problem: Ceres, or the Cholesky factor of its
/// |W| x |W| normal equations (the same equations Ceres forms), for the steps that only
/// identify the working set.
enum class SubproblemSolver { kCeres, kNormalEquations };

/// Solves the subproblem for an independent W in its range-space (dual) form: with
/// H = R^T R, the optimum is z = z0 + H^-1 Z_W^T lambda, where lambda minimises
/// |R^-T Z_W^T lambda - R zh|^2 for any zh with Z_W zh = b_W - x0_W (the bounds' offsets),
/// a least-squares problem in |W| unknowns. The KKT multipliers of the bounds are
/// nu = -2 lambda. With Ceres and W empty, Ceres solves the QP without bounds, min |R z + c|^2.
Eqp solveEqp(const CorridorQp& qp, const NullSpace& ns, ReducedObjective& ro,
             const std::vector<Bound>& W, SubproblemSolver solver, QpSolution& counters) {
  Eqp e;
  const auto nz = ns.Z.cols();
  const auto nw = static_cast<Eigen::Index>(W.size());
  e.x = ro.x0;
  e.nu = Eigen::VectorXd::Zero(nw);
  if (nw == 0 && solver == SubproblemSolver::kCeres) {
    Eigen::VectorXd z;
    if (!solveLinearLeastSquares(ro.R, -ro.c, z, counters.ceres_iterations)) {
      e.why = "Ceres failed on the problem without bounds";
      return e;
    }
    e.x = ns.xp;
    addInZ(ns, z, e.x);
  }
  if (nw > 0) {
    // zh = Z_W^T (Z_W Z_W^T)^-1 (b_W - x0_W); W independent.
    Eigen::MatrixXd ZwT(nz, nw), M(nz, nw);
    Eigen::VectorXd rhs(nw);
    for (Eigen::Index j = 0; j < nw; ++j) {
      const int i = W[static_cast<std::size_t>(j)].index;
      ZwT.col(j) = ns.Z.row(i).transpose();
      M.col(j) = ro.gRow(ns, i);
      rhs(j) = W[static_cast<std::size_t>(j)].sign * qp.h(i) - ro.x0(i);
    }
    Eigen::MatrixXd gram(nw, nw);
    gram.noalias() = ZwT.transpose().lazyProduct(ZwT);  // |W| x |W|: no blocked product
    const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(gram);
    // The Cholesky diagonal of Z_W Z_W^T is that of the triangular QR factor of Z_W^T.
    if (llt.info() != Eigen::Success ||
        llt.matrixLLT().diagonal().minCoeff() <= kRankTol * ZwT.cwiseAbs().maxCoeff()) {
      e.why = "dependent active bounds";
      return e;
    }
    Eigen::VectorXd lambda;
    if (solver == SubproblemSolver::kCeres) {
      const Eigen::VectorXd zh = ZwT * llt.solve(rhs);
      const Eigen::VectorXd v = ro.R.triangularView<Eigen::Upper>() * zh;
      if (!solveLinearLeastSquares(M, v, lambda, counters.ceres_iterations)) {
        e.why = "Ceres failed on an equality-constrained subproblem";
        return e;
      }
    } else {  // M^T M lambda = M^T R zh = Z_W zh = rhs
      Eigen::MatrixXd normal(nw, nw);
      normal.noalias() = M.transpose().lazyProduct(M);
      const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> normal_llt(normal);
      if (normal_llt.info() != Eigen::Success) {
        e.why = "dependent active bounds";
        return e;
      }
      lambda = normal_llt.solve(rhs);
    }
    const Eigen::VectorXd y = ro.R.triangularView<Eigen::Upper>().solve(M * lambda);
    addInZ(ns, y, e.x);
    e.nu = -2.0 * lambda;
  }
  // Certificate: the reduced gradient Z^T (g + sum_W nu_j e_j), 0 at the subproblem optimum.
  Eigen::VectorXd g(qp.n), residual(qp.piece_rows);
  for (int k = 0; k < qp.N; ++k) {
    const auto Ak =
        qp.A.block(k * qp.piece_rows, k * qp.blockSize(), qp.piece_rows, qp.blockSize());
    residual = -qp.a.segment(k * qp.piece_rows, qp.piece_rows);
    residual.noalias() += Ak * e.x.segment(k * qp.blockSize(), qp.blockSize());
    g.segment(k * qp.blockSize(), qp.blockSize()).noalias() = Ak.transpose() * residual;
  }
  g *= 2.0;
  e.gradient_scale = 1.0 + g.cwiseAbs().maxCoeff();
  // The certificate is reported for the Ceres solutions; the steps that only identify the
  // working set skip it.
  if (solver == SubproblemSolver::kCeres) {
    for (Eigen::Index j = 0; j < nw; ++j) g(W[static_cast<std::size_t>(j)].index) += e.nu(j);
    e.stationarity = nz > 0 ? reducedGradient(ns, g).cwiseAbs().maxCoeff() : 0.0;
  } else {
    e.stationarity = std::numeric_limits<double>::quiet_NaN();
  }
  e.ok = e.x.allFinite();
  if (!e.ok) e.why = "non-finite subproblem solution";
  return e;
}

/// Orthonormal basis of the Z rows of W, for independence tests of new bounds.
class RowSpan {
 public:
  RowSpan(const NullSpace& ns, const std::vector<Bound>& W) : ns_(ns) {
    for (const auto& b : W) add(b.index);
  }
  /// Adds row i when it is independent of the span; returns whether it was added.
  bool add(int i) {
    Eigen::VectorXd r = ns_.Z.row(i).transpose();
    const double n0 = r.norm();
    for (const auto& q : basis_) r -= q.dot(r) * q;
    if (r.norm() <= 1e-8 * n0) return false;
    basis_.push_back(r / r.norm());
    return true;
  }

 private:
  const NullSpace& ns_;
  std::vector<Eigen::VectorXd> basis_;
};

/// The independent bounds of `guess` on coordinates that the equalities leave free.
std::vector<Bound> independentBounds(const CorridorQp& qp, const NullSpace& ns,
                                     const std::vector<Bound>& guess) {
  std::vector<Bound> W;
  RowSpan span(ns, W);
  for (const auto& b : guess)
    if (b.index >= 0 && b.index < qp.n && !ns.constant[static_cast<std::size_t>(b.index)] &&
        span.add(b.index))
      W.push_back(b);
  return W;
}

/// Active-set guess from the optimum x without bounds: on each side of each axis of each box,
/// the control point that violates it most. Consecutive control points of a piece move
/// together, so holding the worst one usually pulls its neighbours in.
std::vector<Bound> predictedBounds(const CorridorQp& qp, const NullSpace& ns,
                                   const Eigen::VectorXd& x) {
  std::vector<std::pair<double, Bound>> worst(static_cast<std::size_t>(6 * qp.N),
                                              {kPrimalTol, Bound{-1, 1}});
  for (int i = 0; i < qp.n; ++i) {
    if (ns.constant[static_cast<std::size_t>(i)]) continue;
    const double excess = std::abs(x(i)) - qp.h(i);
    const int sign = x(i) > 0 ? 1 : -1;
    auto& w = worst[static_cast<std::size_t>(2 * (3 * (i / qp.blockSize()) + i % 3) + (sign > 0))];
    if (excess > w.first) w = {excess, Bound{i, sign}};
  }
  std::sort(worst.begin(), worst.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Bound> guess;
  for (const auto& w : worst)
    if (w.second.index >= 0) guess.push_back(w.second);
  return guess;
}

struct ActiveSetResult {
  bool certified = false;
  bool infeasible = false;  // proven: a violated bound is implied by releasable-free active ones
  bool feasible = false;    // x meets equalities and bounds (primal iterates)
  Eigen::VectorXd x;
  double stationarity = std::numeric_limits<double>::quiet_NaN();
  int active = 0;
  std::vector<Bound> working_set;  // bounds held at x, when certified
  std::string why;
};

/// Index of the bound in W with the most negative signed multiplier, or -1 if none.
Eigen::Index worstMultiplier(const std::vector<Bound>& W, const Eqp& e) {
  const double tol = kDualTolRel * e.gradient_scale;
  Eigen::Index worst = -1;
  double worst_value = -tol;
  for (Eigen::Index j = 0; j < e.nu.size(); ++j) {
    const double v = W[static_cast<std::size_t>(j)].sign * e.nu(j);
    if (v < worst_value) {
      worst_value = v;
      worst = j;
    }
  }
  return worst;
}

/// Dual active-set method of Goldfarb and Idnani (Math. Programming 27, 1983), with each
/// equality-constrained subproblem solved by Ceres: start at the optimum without bounds,
/// repeatedly add the most violated bound p, moving along the segment between the current
/// point and the subproblem optimum with p on its face; an active bound whose multiplier
/// reaches zero on the way is dropped. Multipliers stay >= 0, so the loop ends at the KKT
/// point (or proves infeasibility when a violated bound depends on active ones that
/// cannot be released).
ActiveSetResult dualActiveSet(const CorridorQp& qp, const NullSpace& ns, ReducedObjective& ro,
                              const QpSolveOptions& o, SubproblemSolver solver,
                              QpSolution& counters) {
  ActiveSetResult res;
  std::vector<Bound> W;
  std::vector<double> mu;  // mu_j = sign_j * nu_j >= 0, for each bound in W
  int solves = 0;
  auto eqp = [&](const std::vector<Bound>& set) {
    ++solves;
    ++counters.outer_iterations;
    return solveEqp(qp, ns, ro, set, solver, counters);
  };
  // Warm start: the subproblem of a guessed working set is a valid dual start once the bounds
  // with negative multipliers are dropped (x its optimum, all mu >= 0); W = {} always is.
  Eqp e;
  auto start = [&](std::vector<Bound> guess) {
    W = independentBounds(qp, ns, guess);
    while (true) {
      if (solves >= o.max_active_set_iterations) return false;
      e = eqp(W);
      if (!e.ok) {
        if (W.empty()) return false;
        W.clear();
        continue;
      }
      const double dual_tol = kDualTolRel * e.gradient_scale;
      std::vector<Bound> kept;
      mu.clear();
      for (std::size_t j = 0; j < W.size(); ++j) {
        const double m = W[j].sign * e.nu(static_cast<Eigen::Index>(j));
        if (m < -dual_tol) continue;
        kept.push_back(W[j]);
        mu.push_back(std::max(0.0, m));
      }
      if (kept.size() == W.size()) return true;
      W = std::move(kept);
    }
  };
  bool started = start(o.initial_working_set);
  if (started && W.empty() && o.predict_active_set) {
    const std::vector<Bound> guess = predictedBounds(qp, ns, e.x);
    const Eqp unbounded = e;
    if (!guess.empty() && !start(guess)) {  // keep the start without bounds
      W.clear();
      mu.clear();
      e = unbounded;
    }
  }
  if (!started) {
    res.why = e.why.empty() ? "active-set iteration limit reached" : e.why;
    if (e.ok) res.x = e.x;
    return res;
  }
  Eigen::VectorXd x = e.x;
  res.stationarity = e.stationarity;
  while (true) {
    res.x = x;
    res.active = static_cast<int>(W.size());
    // Most violated bound.
    int p = -1;
    double worst = kPrimalTol;
    std::vector<char> in_w(static_cast<std::size_t>(qp.n), 0);
    for (const auto& b : W) in_w[static_cast<std::size_t>(b.index)] = 1;
    for (int i = 0; i < qp.n; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (in_w[si] || ns.constant[si]) continue;
      const double excess = std::abs(x(i)) - qp.h(i);
      if (excess > worst) {
        worst = excess;
        p = i;
      }
    }
    if (p < 0) {
      res.certified = res.feasible = true;
      res.working_set = W;
      return res;
    }
    const Bound bp{p, x(p) > 0 ? 1 : -1};
    double mu_p = 0.0;
    while (true) {
      if (solves >= o.max_active_set_iterations) {
        res.why = "active-set iteration limit reached";
        return res;
      }
      RowSpan span(ns, W);
      if (!span.add(p)) {
        // Pure dual step: a_p = sum_j r_j a_j; raise mu_p until some mu_j reaches zero.
        Eigen::MatrixXd Aw(ns.Z.cols(), static_cast<Eigen::Index>(W.size()));
        for (std::size_t j = 0; j < W.size(); ++j)
          Aw.col(static_cast<Eigen::Index>(j)) = W[j].sign * ns.Z.row(W[j].index).transpose();
        const Eigen::VectorXd ap = bp.sign * ns.Z.row(p).transpose();
        const Eigen::VectorXd r = Aw.colPivHouseholderQr().solve(ap);
        double t = std::numeric_limits<double>::infinity();
        std::size_t drop = 0;
        for (std::size_t j = 0; j < W.size(); ++j) {
          const double rj = r(static_cast<Eigen::Index>(j));
          if (rj > 1e-12 && mu[j] / rj < t) {
            t = mu[j] / rj;
            drop = j;
          }
        }
        if (!std::isfinite(t)) {
          res.why = "a violated bound is implied by the active ones (dual unbounded)";
          res.infeasible = true;
          return res;
        }
        for (std::size_t j = 0; j < W.size(); ++j) mu[j] -= t * r(static_cast<Eigen::Index>(j));
        mu_p += t;
        W.erase(W.begin() + static_cast<std::ptrdiff_t>(drop));
        mu.erase(mu.begin() + static_cast<std::ptrdiff_t>(drop));
        continue;
      }
      std::vector<Bound> Wp = W;
      Wp.push_back(bp);
      const Eqp e1 = eqp(Wp);
      if (!e1.ok) {
        res.why = e1.why;
        return res;
      }
      // Along t in [0, 1]: mu_j(t) = mu_j + t (mu1_j - mu_j); find the first that hits zero.
      double t = 1.0;
      std::ptrdiff_t drop = -1;
      for (std::size_t j = 0; j < W.size(); ++j) {
        const double m1 = W[j].sign * e1.nu(static_cast<Eigen::Index>(j));
        if (m1 < 0 && mu[j] - m1 > 0) {
          const double tj = mu[j] / (mu[j] - m1);
          if (tj < t) {
            t = tj;
            drop = static_cast<std::ptrdiff_t>(j);
          }
        }
      }
      const double m1p = bp.sign * e1.nu(static_cast<Eigen::Index>(W.size()));
      if (drop < 0) {  // full step: p joins the active set
        x = e1.x;
        for (std::size_t j = 0; j < W.size(); ++j)
          mu[j] = W[j].sign * e1.nu(static_cast<Eigen::Index>(j));
        W.push_back(bp);
        mu.push_back(std::max(0.0, m1p));
        res.stationarity = e1.stationarity;
        break;
      }
      x += t * (e1.x - x);
      for (std::size_t j = 0; j < W.size(); ++j)
        mu[j] += t * (W[j].sign * e1.nu(static_cast<Eigen::Index>(j)) - mu[j]);
      mu_p += t * (m1p - mu_p);
      W.erase(W.begin() + drop);
      mu.erase(mu.begin() + drop);
    }
  }
}

/// Ceres solves the QP with the bounds of W held (W empty: the QP without bounds), and the
/// KKT conditions are checked on its solution: every other bound met, every multiplier of W
/// of the right sign, the reduced gradient reported.
ActiveSetResult solveAtWorkingSet(const CorridorQp& qp, const NullSpace& ns, ReducedObjective& ro,
                                  const std::vector<Bound>& W, QpSolution& counters) {
  ActiveSetResult res;
  const Eqp e = solveEqp(qp, ns, ro, W, SubproblemSolver::kCeres, counters);
  if (!e.ok) {
    res.why = e.why;
    return res;
  }
  res.x = e.x;
  res.stationarity = e.stationarity;
  res.active = static_cast<int>(W.size());
  std::vector<char> in_w(static_cast<std::size_t>(qp.n), 0);
  for (const auto& b : W) in_w[static_cast<std::size_t>(b.index)] = 1;
  for (int i = 0; i < qp.n; ++i) {
    const auto si = static_cast<std::size_t>(i);
    if (!in_w[si] && !ns.constant[si] && std::abs(e.x(i)) - qp.h(i) > kPrimalTol) {
      res.why = "the Ceres solution violates a bound outside the working set";
      return res;
    }
  }
  if (worstMultiplier(W, e) >= 0) {
    res.why = "the Ceres solution has a multiplier of the wrong sign";
    return res;
  }
  res.certified = res.feasible = true;
  res.working_set = W;
  return res;
}

/// Classical primal active-set loop from a point x near feasibility: steps toward each
/// subproblem's solution up to the first blocking bound, which joins W; drops the most
/// negative multiplier at a subproblem optimum. Iterates stay feasible.
ActiveSetResult primalActiveSet(const CorridorQp& qp, const NullSpace& ns, ReducedObjective& ro,
                                const Eigen::VectorXd& x_start, const QpSolveOptions& o,
                                QpSolution& counters) {
  ActiveSetResult res;
  // Start: the bounds x_start nearly touches (independent ones), and the projection of
  // x_start onto {C x = d, x_W = b_W}.
  std::vector<Bound> W;
  {
    RowSpan span(ns, W);
    for (int i = 0; i < qp.n; ++i)
      if (!ns.constant[static_cast<std::size_t>(i)] &&
          std::abs(x_start(i)) >= qp.h(i) - kNearBound && span.add(i))
        W.push_back({i, x_start(i) > 0 ? 1 : -1});
  }
  Eigen::VectorXd x;
  {
    Eigen::VectorXd z = coordinates(ns, x_start);
    if (!W.empty()) {
      const auto nz = ns.Z.cols();
      Eigen::MatrixXd ZwT(nz, static_cast<Eigen::Index>(W.size()));
      Eigen::VectorXd rhs(ZwT.cols());
      for (std::size_t j = 0; j < W.size(); ++j) {
        ZwT.col(static_cast<Eigen::Index>(j)) = ns.Z.row(W[j].index).transpose();
        rhs(static_cast<Eigen::Index>(j)) = W[j].sign * qp.h(W[j].index) - ns.xp(W[j].index);
      }
      // Minimal change of z that puts the W coordinates on their faces.
      const Eigen::VectorXd lam = (ZwT.transpose() * ZwT).ldlt().solve(rhs - ZwT.transpose() * z);
      z += ZwT * lam;
    }
    x = ns.xp + ns.Z * z;
  }
  for (int it = 0; it < o.max_active_set_iterations; ++it) {
    ++counters.outer_iterations;
    const Eqp e = solveEqp(qp, ns, ro, W, SubproblemSolver::kCeres, counters);
    if (!e.ok) {
      res.why = e.why;
      break;
    }
    const Eigen::VectorXd p = e.x - x;
    std::vector<char> in_w(static_cast<std::size_t>(qp.n), 0);
    for (const auto& b : W) in_w[static_cast<std::size_t>(b.index)] = 1;
    double alpha = 1.0;
    int blocking = -1;
    for (int i = 0; i < qp.n; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (in_w[si] || ns.constant[si] || std::abs(p(i)) < 1e-15) continue;
      const double face = p(i) > 0 ? qp.h(i) : -qp.h(i);
      if (std::abs(e.x(i)) <= qp.h(i) + kPrimalTol) continue;  // the full step stays inside
      const double a = std::max(0.0, (face - x(i)) / p(i));
      if (a < alpha) {
        alpha = a;
        blocking = i;
      }
    }
    x += alpha * p;
    res.x = x;
    res.stationarity = e.stationarity;
    res.active = static_cast<int>(W.size());
    if (blocking >= 0) {
      RowSpan span(ns, W);
      if (!span.add(blocking)) {
        res.why = "blocking bound depends on the active ones";
        break;
      }
      W.push_back({blocking, p(blocking) > 0 ? 1 : -1});
      continue;
    }
    const Eigen::Index worst = worstMultiplier(W, e);
    if (worst >= 0) {
      W.erase(W.begin() + worst);
      continue;
    }
    res.certified = true;
    res.working_set = W;
    break;
  }
  if (res.why.empty() && !res.certified) res.why = "active-set iteration limit reached";
  if (res.x.size() == qp.n) {
    const double excess = (res.x.cwiseAbs() - qp.h).maxCoeff();
    res.feasible =
        excess <= kPrimalTol && (qp.C * res.x - qp.d).cwiseAbs().maxCoeff() <= kPrimalTol;
  }
  return res;
}

void clampToBounds(const CorridorQp& qp, Eigen::VectorXd& x) {
  x = x.cwiseMax(-qp.h).cwiseMin(qp.h);
}

/// Augmented Lagrangian on the equalities; each inner problem is solved by Ceres with the
/// corridor as parameter bounds. Returns true when |C x - d|_inf <= equality_tolerance.
bool augmentedLagrangian(const CorridorQp& qp, Eigen::VectorXd& x, const QpSolveOptions& o,
                         QpSolution& counters, double& residual) {
  const int B = qp.blockSize();
  clampToBounds(qp, x);
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<std::unique_ptr<LinearCostFunction>> costs;
  for (int k = 0; k < qp.N; ++k) {
    costs.push_back(
        std::make_unique<LinearCostFunction>(std::vector<LinearCostFunction::Jacobian>{qp.A.block(
                                                 k * qp.piece_rows, k * B, qp.piece_rows, B)},
                                             qp.a.segment(k * qp.piece_rows, qp.piece_rows)));
    problem.AddResidualBlock(costs.back().get(), nullptr, x.data() + k * B);
  }
  for (int k = 0; k < qp.N; ++k) {
    for (int c = 0; c < B; ++c) {
      problem.SetParameterLowerBound(x.data() + k * B, c, -qp.h(k * B + c));
      problem.SetParameterUpperBound(x.data() + k * B, c, qp.h(k * B + c));
    }
  }
  // Penalty scaled to the objective's curvature (rows of C have unit max coefficient).
  double mu = 10.0 * std::max(1.0, qp.A.colwise().squaredNorm().mean());
  const double mu_max = 1e10 * mu;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(qp.C.rows());
  std::vector<LinearCostFunction*> group_costs;
  auto groupRhs = [&](const CorridorQp::Group& g) -> Eigen::VectorXd {
    return std::sqrt(mu) * qp.d.segment(g.row_begin, g.rows) -
           y.segment(g.row_begin, g.rows) / std::sqrt(mu);
  };
  for (const auto& g : qp.groups) {
    std::vector<LinearCostFunction::Jacobian> J;
    std::vector<double*> blocks;
    for (int p = g.first_piece; p < g.first_piece + g.num_pieces; ++p) {
      J.push_back(std::sqrt(mu) * qp.C.block(g.row_begin, p * B, g.rows, B));
      blocks.push_back(x.data() + p * B);
    }
    costs.push_back(std::make_unique<LinearCostFunction>(std::move(J), groupRhs(g)));
    group_costs.push_back(costs.back().get());
    problem.AddResidualBlock(costs.back().get(), nullptr, blocks);
  }
  const auto opts = ceresOptions(o.max_ceres_iterations, qp.n <= kDenseLimit);
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < o.max_al_iterations; ++it) {
    ++counters.outer_iterations;
    ceres::Solver::Summary summary;
    ceres::Solve(opts, &problem, &summary);
    counters.ceres_iterations += countIterations(summary);
    if (!summary.IsSolutionUsable() || !x.allFinite()) return false;
    const Eigen::VectorXd c = qp.C * x - qp.d;
    residual = c.cwiseAbs().maxCoeff();
    if (residual <= o.equality_tolerance) return true;
    y += mu * c;
    if (residual > 0.25 * previous) mu = std::min(10.0 * mu, mu_max);
    previous = residual;
    for (std::size_t gi = 0; gi < qp.groups.size(); ++gi) {
      const auto& g = qp.groups[gi];
      for (int p = 0; p < g.num_pieces; ++p)
        group_costs[gi]->jacobian(static_cast<std::size_t>(p)) =
            std::sqrt(mu) * qp.C.block(g.row_begin, (g.first_piece + p) * B, g.rows, B);
      group_costs[gi]->rhs() = groupRhs(g);
    }
  }
  return false;
}

}  // namespace

Eigen::Matrix3Xd CorridorQp::worldControlPoints(const Eigen::VectorXd& x, int piece) const {
  Eigen::Matrix3Xd P(3, K + 1);
  for (int i = 0; i <= K; ++i)
    P.col(i) = boxes[static_cast<std::size_t>(piece)].fromLocal(x.segment<3>(index(piece, i, 0)));
  return P;
}

CorridorQp buildCorridorQp(int K, int continuity, double lambda, const std::vector<double>& T,
                           const std::vector<OrientedBox>& boxes, const Eigen::Vector3d& x0,
                           const Eigen::Vector3d& v0, const Eigen::Vector3d& a0,
                           const std::vector<Eigen::Vector3d>& viewpoints) {
  CorridorQp qp;
  qp.K = K;
  qp.N = static_cast<int>(boxes.size());
  qp.continuity = continuity;
  qp.n = 3 * (K + 1) * qp.N;
  qp.T = T;
  qp.boxes = boxes;
  const int N = qp.N;

  // Objective: jerk integral of piece k = (K(K-1)(K-2))^2 / T^5 * sum_axes d^T G d with d the
  // third differences of the control points and G the degree-(K-3) Bernstein Gram matrix;
  // it is rotation invariant, so it reads the same in box coordinates.
  qp.jerk_rows = 3 * (K - 2);
  qp.piece_rows = qp.jerk_rows + 3;
  qp.A = Eigen::MatrixXd::Zero(N * qp.piece_rows, qp.n);
  qp.a = Eigen::VectorXd::Zero(N * qp.piece_rows);
  const Eigen::MatrixXd L = bernstein::gramMatrix(K - 3).llt().matrixL();
  const Eigen::MatrixXd M = L.transpose() * bernstein::differenceMatrix(K, 3);
  const double sl = std::sqrt(lambda);
  for (int k = 0; k < N; ++k) {
    const auto sk = static_cast<std::size_t>(k);
    const double f = bernstein::fallingFactorial(K, 3) / std::pow(T[sk], 2.5);
    const int r0 = k * qp.piece_rows;
    for (int ax = 0; ax < 3; ++ax)
      for (int q = 0; q < K - 2; ++q)
        for (int i = 0; i <= K; ++i) qp.A(r0 + ax * (K - 2) + q, qp.index(k, i, ax)) = f * M(q, i);
    const Eigen::Vector3d w = boxes[sk].toLocal(viewpoints[sk]);
    for (int ax = 0; ax < 3; ++ax) {
      qp.A(r0 + qp.jerk_rows + ax, qp.index(k, K, ax)) = sl;
      qp.a(r0 + qp.jerk_rows + ax) = sl * w(ax);
    }
  }

  // Equalities, world frame: sign * (j-th derivative at the start or end of piece k).
  const int rows = 9 + (N - 1) * 3 * (continuity + 1);
  qp.C = Eigen::MatrixXd::Zero(rows, qp.n);
  qp.d = Eigen::VectorXd::Zero(rows);
  std::vector<Eigen::MatrixXd> differences;
  for (int j = 0; j <= std::max(2, continuity); ++j)
    differences.push_back(bernstein::differenceMatrix(K, j));
  auto addDerivative = [&](int row, int k, bool at_end, int j, double sign) {
    const auto sk = static_cast<std::size_t>(k);
    const Eigen::MatrixXd& D = differences[static_cast<std::size_t>(j)];
    const double scale = sign * bernstein::fallingFactorial(K, j) / std::pow(T[sk], j);
    for (int i = 0; i <= K; ++i) {
      const double f = D(at_end ? K - j : 0, i);
      if (f != 0.0) qp.C.block<3, 3>(row, qp.index(k, i, 0)) += scale * f * boxes[sk].axes;
    }
    if (j == 0) qp.d.segment<3>(row) -= sign * boxes[sk].center;
  };
  int row = 0;
  const Eigen::Vector3d given[3] = {x0, v0, a0};
  qp.groups.push_back({0, 9, 0, 1});
  for (int j = 0; j < 3; ++j, row += 3) {
    addDerivative(row, 0, false, j, 1.0);
    qp.d.segment<3>(row) += given[j];
  }
  for (int k = 0; k + 1 < N; ++k) {
    qp.groups.push_back({row, 3 * (continuity + 1), k, 2});
    for (int j = 0; j <= continuity; ++j, row += 3) {
      addDerivative(row, k, true, j, 1.0);
      addDerivative(row, k + 1, false, j, -1.0);
    }
  }
  for (int r = 0; r < rows; ++r) {
    const double s = qp.C.row(r).cwiseAbs().maxCoeff();
    qp.C.row(r) /= s;
    qp.d(r) /= s;
  }

  qp.h.resize(qp.n);
  for (int k = 0; k < N; ++k)
    for (int i = 0; i <= K; ++i)
      for (int ax = 0; ax < 3; ++ax)
        qp.h(qp.index(k, i, ax)) = boxes[static_cast<std::size_t>(k)].half_extents(ax);
  return qp;
}

QpSolution solveCorridorQp(const CorridorQp& qp, const QpSolveOptions& o) {
  QpSolution sol;
  NullSpace ns;
  if (!computeNullSpace(qp, ns, sol.message)) return sol;
  ReducedObjective ro;
  if (!reduceObjective(qp, ns, ro, sol.message)) return sol;
  auto finish = [&](const ActiveSetResult& as) {
    sol.x = as.x;
    clampToBounds(qp, sol.x);  // moves coordinates by <= kPrimalTol
    sol.solved = true;
    sol.certified = as.certified;
    sol.active = as.active;
    sol.working_set = as.working_set;
    sol.stationarity = as.stationarity;
  };
  Eigen::VectorXd x = ns.xp;
  std::string first_why;
  if (!o.augmented_lagrangian_first) {
    // The dual active set finds the working set with normal-equation steps; Ceres then solves
    // the QP at that working set, and its solution is certified. Should the certificate fail,
    // the dual active set goes on from there with a Ceres solve at every step.
    ActiveSetResult as = dualActiveSet(
        qp, ns, ro, o,
        o.ceres_every_step ? SubproblemSolver::kCeres : SubproblemSolver::kNormalEquations, sol);
    if (as.certified && !o.ceres_every_step) {
      const std::vector<Bound> found = as.working_set;
      as = solveAtWorkingSet(qp, ns, ro, found, sol);
      if (as.certified) {
        finish(as);
        return sol;
      }
      QpSolveOptions per_step = o;
      per_step.initial_working_set = found;
      per_step.max_active_set_iterations = o.max_active_set_iterations - sol.outer_iterations;
      if (per_step.max_active_set_iterations > 0)
        as = dualActiveSet(qp, ns, ro, per_step, SubproblemSolver::kCeres, sol);
    }
    if (as.certified) {
      finish(as);
      return sol;
    }
    if (as.infeasible) {
      sol.infeasible = true;
      sol.message = "corridor QP infeasible: " + as.why;
      return sol;
    }
    sol.used_fallback = true;
    first_why = "dual active set: " + as.why + "; ";
    if (as.x.size() == qp.n && as.x.allFinite()) x = as.x;
  }
  double residual = std::numeric_limits<double>::infinity();
  const bool al_ok = augmentedLagrangian(qp, x, o, sol, residual);
  // Polish the AL point with the primal active-set loop (exact equalities, KKT certificate).
  const ActiveSetResult polished = primalActiveSet(qp, ns, ro, x, o, sol);
  std::ostringstream os;
  os << first_why << "AL equality residual " << residual << (al_ok ? "" : " (not converged)");
  if (polished.certified) {
    finish(polished);
    sol.message = first_why.empty() ? "" : os.str() + "; polished and certified";
    return sol;
  }
  os << "; polishing: " << polished.why;
  sol.message = os.str();
  if (polished.feasible) finish(polished);
  return sol;
}

}  // namespace cinechaser
