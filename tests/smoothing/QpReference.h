#pragma once
// Independent reference for the smoother's QP, for tests and benchmarks only.
// The problem is rebuilt from scratch in the monomial (power) basis, world frame:
// piece k, axis a: x(u) = sum_j c_j u^j, u in [0, T_k]. Jerk integral, waypoint term,
// initial state and continuity are written directly from that basis; the corridor is
// the paper's A_k x <= b_k applied to the Bezier control points obtained by the
// power-to-Bernstein conversion. Solved by the KKT system (no inequalities) or by a
// Mehrotra predictor-corrector interior-point method (with inequalities).
#include <cinechaser/smoothing/SmootherInput.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

namespace cinechaser::qpref {

struct ReferenceQp {
  int K = 0, N = 0, continuity = 2;
  double lambda = 0;
  std::vector<double> T;
  std::vector<Eigen::Vector3d> viewpoints;
  // min 0.5 c'Hc + g'c + c0 s.t. E c = e, G c <= h
  Eigen::MatrixXd H, E, G;
  Eigen::VectorXd g, e, h;
  double c0 = 0;
  int var(int k, int a, int j) const { return (k * 3 + a) * (K + 1) + j; }
  int size() const { return 3 * N * (K + 1); }
  /// Paper objective jerk + lambda * sum |x(t_k) - v_k|^2.
  double objective(const Eigen::VectorXd& c) const { return 0.5 * c.dot(H * c) + g.dot(c) + c0; }
  double jerkIntegral(const Eigen::VectorXd& c) const;
  /// Position of piece k at local time u.
  Eigen::Vector3d position(const Eigen::VectorXd& c, int k, double u) const {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j <= K; ++j) p(a) += c(var(k, a, j)) * std::pow(u, j);
    return p;
  }
};

inline double binom(int n, int k) {
  double r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}

inline double factorialRatio(int j, int q) {  // j! / (j-q)!
  double r = 1;
  for (int i = 0; i < q; ++i) r *= (j - i);
  return r;
}

/// Jerk Gram block for one axis of a piece: integral_0^T x'''(u)^2 du = c' J c.
inline Eigen::MatrixXd jerkBlock(int K, double T) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(K + 1, K + 1);
  for (int i = 3; i <= K; ++i)
    for (int j = 3; j <= K; ++j) {
      const int p = i + j - 5;
      J(i, j) = factorialRatio(i, 3) * factorialRatio(j, 3) * std::pow(T, p) / p;
    }
  return J;
}

inline double ReferenceQp::jerkIntegral(const Eigen::VectorXd& c) const {
  double s = 0;
  for (int k = 0; k < N; ++k) {
    const Eigen::MatrixXd J = jerkBlock(K, T[static_cast<std::size_t>(k)]);
    for (int a = 0; a < 3; ++a) {
      const Eigen::VectorXd ca = c.segment(var(k, a, 0), K + 1);
      s += ca.dot(J * ca);
    }
  }
  return s;
}

inline ReferenceQp buildReference(const SmootherInput& in, int K, int continuity, double lambda,
                                  bool with_boxes) {
  ReferenceQp q;
  q.K = K;
  q.N = static_cast<int>(in.boxes.size());
  q.continuity = continuity;
  q.lambda = lambda;
  for (std::size_t k = 0; k < in.boxes.size(); ++k) {
    q.T.push_back(in.knots[k + 1] - in.knots[k]);
    q.viewpoints.push_back(toEigen(in.viewpoints[k]));
  }
  const int n = q.size();
  q.H = Eigen::MatrixXd::Zero(n, n);
  q.g = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < q.N; ++k) {
    const double T = q.T[static_cast<std::size_t>(k)];
    const Eigen::MatrixXd J = jerkBlock(K, T);
    for (int a = 0; a < 3; ++a) {
      const int o = q.var(k, a, 0);
      q.H.block(o, o, K + 1, K + 1) += 2.0 * J;
      Eigen::VectorXd ev(K + 1);
      for (int j = 0; j <= K; ++j) ev(j) = std::pow(T, j);
      const double v = q.viewpoints[static_cast<std::size_t>(k)](a);
      q.H.block(o, o, K + 1, K + 1) += 2.0 * lambda * ev * ev.transpose();
      q.g.segment(o, K + 1) += -2.0 * lambda * v * ev;
      q.c0 += lambda * v * v;
    }
  }
  const int m = 9 + (q.N - 1) * 3 * (continuity + 1);
  q.E = Eigen::MatrixXd::Zero(m, n);
  q.e = Eigen::VectorXd::Zero(m);
  int row = 0;
  const Eigen::Vector3d x0 = toEigen(in.x0), v0 = toEigen(in.v0), a0 = toEigen(in.a0);
  for (int a = 0; a < 3; ++a) {
    q.E(row, q.var(0, a, 0)) = 1;
    q.e(row++) = x0(a);
    q.E(row, q.var(0, a, 1)) = 1;
    q.e(row++) = v0(a);
    q.E(row, q.var(0, a, 2)) = 2;
    q.e(row++) = a0(a);
  }
  for (int k = 0; k + 1 < q.N; ++k) {
    const double T = q.T[static_cast<std::size_t>(k)];
    for (int d = 0; d <= continuity; ++d)
      for (int a = 0; a < 3; ++a) {
        for (int j = d; j <= K; ++j)
          q.E(row, q.var(k, a, j)) = factorialRatio(j, d) * std::pow(T, j - d);
        q.E(row, q.var(k + 1, a, d)) = -factorialRatio(d, d);
        ++row;
      }
  }
  if (with_boxes) {
    q.G = Eigen::MatrixXd::Zero(6 * (K + 1) * q.N, n);
    q.h = Eigen::VectorXd::Zero(q.G.rows());
    int r = 0;
    for (int k = 0; k < q.N; ++k) {
      Eigen::Matrix<double, 6, 3> Ab;
      Eigen::Matrix<double, 6, 1> bb;
      in.boxes[static_cast<std::size_t>(k)].halfspaces(Ab, bb);
      const double T = q.T[static_cast<std::size_t>(k)];
      for (int i = 0; i <= K; ++i)
        for (int f = 0; f < 6; ++f, ++r) {
          for (int a = 0; a < 3; ++a)
            for (int j = 0; j <= i; ++j)
              q.G(r, q.var(k, a, j)) += Ab(f, a) * binom(i, j) / binom(K, j) * std::pow(T, j);
          q.h(r) = bb(f);
        }
    }
  } else {
    q.G.resize(0, n);
    q.h.resize(0);
  }
  return q;
}

/// Exact solution of the equality-constrained QP via its KKT system.
inline Eigen::VectorXd solveKkt(const ReferenceQp& q) {
  const int n = q.size(), m = static_cast<int>(q.E.rows());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + m, n + m);
  K.topLeftCorner(n, n) = q.H;
  K.topRightCorner(n, m) = q.E.transpose();
  K.bottomLeftCorner(m, n) = q.E;
  Eigen::VectorXd rhs(n + m);
  rhs << -q.g, q.e;
  return K.fullPivLu().solve(rhs).head(n);
}

struct IpResult {
  Eigen::VectorXd x;
  bool converged = false;
  int iterations = 0;
  int active = 0;  ///< inequalities with slack < 1e-7
};

/// Mehrotra predictor-corrector interior point for the QP with inequalities.
inline IpResult solveInteriorPoint(const ReferenceQp& q, double tol = 1e-11, int max_iter = 200) {
  const int n = q.size(), m = static_cast<int>(q.E.rows()), p = static_cast<int>(q.G.rows());
  IpResult res;
  Eigen::VectorXd x = solveKkt(q), y = Eigen::VectorXd::Zero(m);
  Eigen::VectorXd s = (q.h - q.G * x).cwiseMax(1.0), z = Eigen::VectorXd::Ones(p);
  const double scale = 1.0 + std::max(q.H.cwiseAbs().maxCoeff(), q.g.cwiseAbs().maxCoeff());
  for (int it = 0; it < max_iter; ++it) {
    res.iterations = it;
    const Eigen::VectorXd rd = q.H * x + q.g + q.E.transpose() * y + q.G.transpose() * z;
    const Eigen::VectorXd re = q.E * x - q.e;
    const Eigen::VectorXd ri = q.G * x + s - q.h;
    const double mu = s.dot(z) / p;
    if (rd.cwiseAbs().maxCoeff() < tol * scale && re.cwiseAbs().maxCoeff() < tol &&
        ri.cwiseAbs().maxCoeff() < tol && mu < tol) {
      res.converged = true;
      break;
    }
    const Eigen::VectorXd w = z.cwiseQuotient(s);
    Eigen::MatrixXd KK = Eigen::MatrixXd::Zero(n + m, n + m);
    KK.topLeftCorner(n, n) = q.H + q.G.transpose() * w.asDiagonal() * q.G;
    KK.topRightCorner(n, m) = q.E.transpose();
    KK.bottomLeftCorner(m, n) = q.E;
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(KK);
    auto direction = [&](const Eigen::VectorXd& rc, Eigen::VectorXd& dx, Eigen::VectorXd& dy,
                         Eigen::VectorXd& ds, Eigen::VectorXd& dz) {
      // rc: right-hand side of Z ds + S dz = rc
      Eigen::VectorXd rhs(n + m);
      rhs << -rd - q.G.transpose() * (rc + z.cwiseProduct(ri)).cwiseQuotient(s), -re;
      const Eigen::VectorXd sol = lu.solve(rhs);
      dx = sol.head(n);
      dy = sol.tail(m);
      ds = -ri - q.G * dx;
      dz = (rc - z.cwiseProduct(ds)).cwiseQuotient(s);
    };
    auto maxStep = [](const Eigen::VectorXd& v, const Eigen::VectorXd& dv) {
      double a = 1.0;
      for (Eigen::Index i = 0; i < v.size(); ++i)
        if (dv(i) < 0) a = std::min(a, -v(i) / dv(i));
      return a;
    };
    Eigen::VectorXd dx, dy, ds, dz;
    direction(-s.cwiseProduct(z), dx, dy, ds, dz);
    const double aa = std::min(maxStep(s, ds), maxStep(z, dz));
    const double mu_aff = (s + aa * ds).dot(z + aa * dz) / p;
    const double sigma = std::pow(mu_aff / mu, 3);
    const Eigen::VectorXd rc =
        -s.cwiseProduct(z) - ds.cwiseProduct(dz) + Eigen::VectorXd::Constant(p, sigma * mu);
    direction(rc, dx, dy, ds, dz);
    const double a = std::min(1.0, 0.995 * std::min(maxStep(s, ds), maxStep(z, dz)));
    x += a * dx;
    y += a * dy;
    s += a * ds;
    z += a * dz;
  }
  res.x = x;
  for (Eigen::Index i = 0; i < s.size(); ++i) res.active += s(i) < 1e-7;
  return res;
}

/// A corridor case like the preplanner's: viewpoints stepping forward with a random zigzag,
/// one box of half-width r_c around each segment v_{k-1} -> v_k (v_0 = x0), pieces of T s.
inline SmootherInput makeCorridorCase(int N, double r_c, unsigned seed, double T = 1.0,
                                      double step = 1.0, double zig = 0.6) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SmootherInput in;
  in.x0 = {0.0, 0.0, 1.5};
  in.v0 = {0.6 + 0.2 * u(rng), 0.1 * u(rng), 0.05 * u(rng)};
  in.a0 = {0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng)};
  in.knots.push_back(0.0);
  Eigen::Vector3d prev = toEigen(in.x0);
  for (int k = 0; k < N; ++k) {
    const Eigen::Vector3d v = prev + Eigen::Vector3d(step, zig * u(rng), 0.3 * u(rng));
    in.viewpoints.push_back(toTPoint(v));
    in.boxes.push_back(OrientedBox::aroundSegment(prev, v, r_c));
    in.knots.push_back(in.knots.back() + T * (1.0 + 0.2 * u(rng)));
    prev = v;
  }
  return in;
}

/// Monomial coefficients (reference layout) of the smoother's Bezier result, via the
/// Bernstein-to-power conversion c_j T^j = C(K,j) sum_{i<=j} (-1)^{j-i} C(j,i) P_i.
template <typename Trajectory>
Eigen::VectorXd toMonomial(const ReferenceQp& q, const Trajectory& tr) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(q.size());
  for (int k = 0; k < q.N; ++k) {
    const auto& P = tr.controlPoints(static_cast<std::size_t>(k));
    const double T = q.T[static_cast<std::size_t>(k)];
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j <= q.K; ++j) {
        double b = 0;
        for (int i = 0; i <= j; ++i) b += (((j - i) % 2) ? -1.0 : 1.0) * binom(j, i) * P(a, i);
        c(q.var(k, a, j)) = binom(q.K, j) * b / std::pow(T, j);
      }
  }
  return c;
}

}  // namespace cinechaser::qpref
