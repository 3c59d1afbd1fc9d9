#pragma once
// Exact restriction of a trilinear field (values at the cell centres of a GridGeometry,
// clamped outside the box of centres as in Esdf::distance and VisibilityField::interpolate)
// to a straight segment: the segment splits at every centre plane it crosses, and on each
// piece the field is one cubic polynomial of the segment parameter.
#include <cinechaser/world/GridGeometry.h>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace cinechaser {
namespace detail {

/// One piece s in [s0, s1] of the segment a + s (b - a); on it the interpolation weights of
/// axis `ax` are (1 - u, u) for the centres i0[ax], i1[ax], with u = alpha + beta * (s - s0).
struct TrilinearPiece {
  double s0 = 0, s1 = 0;
  int i0[3] = {0, 0, 0}, i1[3] = {0, 0, 0};
  double alpha[3] = {0, 0, 0}, beta[3] = {0, 0, 0};
};

/// Calls f(const TrilinearPiece&) for consecutive pieces covering s in [0, 1].
template <class F>
void forEachTrilinearPiece(const GridGeometry& g, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b, std::vector<double>& breaks, F&& f) {
  const double r = g.resolution;
  const double mins[3] = {g.min.x, g.min.y, g.min.z};
  const int n[3] = {g.nx, g.ny, g.nz};
  const Eigen::Vector3d d = b - a;
  breaks.clear();
  breaks.push_back(0.0);
  breaks.push_back(1.0);
  for (int ax = 0; ax < 3; ++ax) {
    if (d[ax] == 0.0 || n[ax] <= 1) continue;
    const double lo = std::min(a[ax], b[ax]), hi = std::max(a[ax], b[ax]);
    const int first = std::max(0, static_cast<int>(std::ceil((lo - mins[ax]) / r - 0.5)));
    const int last = std::min(n[ax] - 1, static_cast<int>(std::floor((hi - mins[ax]) / r - 0.5)));
    for (int i = first; i <= last; ++i) {
      const double s = (mins[ax] + (i + 0.5) * r - a[ax]) / d[ax];
      if (s > 0.0 && s < 1.0) breaks.push_back(s);
    }
  }
  std::sort(breaks.begin(), breaks.end());
  TrilinearPiece p;
  for (std::size_t q = 0; q + 1 < breaks.size(); ++q) {
    p.s0 = breaks[q];
    p.s1 = breaks[q + 1];
    if (!(p.s1 > p.s0)) continue;
    const double sm = 0.5 * (p.s0 + p.s1);
    for (int ax = 0; ax < 3; ++ax) {
      const double u_mid = (a[ax] + sm * d[ax] - mins[ax]) / r - 0.5;
      if (n[ax] <= 1 || !(u_mid > 0.0)) {
        p.i0[ax] = 0, p.i1[ax] = n[ax] > 1 ? 1 : 0, p.alpha[ax] = 0.0, p.beta[ax] = 0.0;
      } else if (u_mid >= n[ax] - 1) {
        p.i0[ax] = n[ax] - 2, p.i1[ax] = n[ax] - 1, p.alpha[ax] = 1.0, p.beta[ax] = 0.0;
      } else {
        p.i0[ax] = static_cast<int>(std::floor(u_mid));
        p.i1[ax] = p.i0[ax] + 1;
        p.beta[ax] = d[ax] / r;
        p.alpha[ax] = (a[ax] + p.s0 * d[ax] - mins[ax]) / r - 0.5 - p.i0[ax];
      }
    }
    f(p);
  }
}

/// Cubic coefficients (in tau = s - s0) of the interpolant on a piece, from its 8 corner
/// values v[c], bit 0 of c selecting i1 on x, bit 1 on y, bit 2 on z.
inline std::array<double, 4> pieceCubic(const TrilinearPiece& p, const double v[8]) {
  // Along x: 4 linear polynomials, then y: 2 quadratics, then z: 1 cubic.
  double L[4][2];
  for (int yz = 0; yz < 4; ++yz) {
    const double v0 = v[yz << 1], v1 = v[(yz << 1) | 1];
    L[yz][0] = v0 + (v1 - v0) * p.alpha[0];
    L[yz][1] = (v1 - v0) * p.beta[0];
  }
  double Q[2][3];
  for (int z = 0; z < 2; ++z) {
    const double* l0 = L[z << 1];
    const double* l1 = L[(z << 1) | 1];
    const double d0 = l1[0] - l0[0], d1 = l1[1] - l0[1];
    Q[z][0] = l0[0] + d0 * p.alpha[1];
    Q[z][1] = l0[1] + d0 * p.beta[1] + d1 * p.alpha[1];
    Q[z][2] = d1 * p.beta[1];
  }
  const double e0 = Q[1][0] - Q[0][0], e1 = Q[1][1] - Q[0][1], e2 = Q[1][2] - Q[0][2];
  return {Q[0][0] + e0 * p.alpha[2], Q[0][1] + e0 * p.beta[2] + e1 * p.alpha[2],
          Q[0][2] + e1 * p.beta[2] + e2 * p.alpha[2], e2 * p.beta[2]};
}

inline double cubicValue(const std::array<double, 4>& c, double t) {
  return c[0] + t * (c[1] + t * (c[2] + t * c[3]));
}

/// Exact minimum of the cubic over [0, T] (endpoints and stationary points).
inline double cubicMin(const std::array<double, 4>& c, double T) {
  double m = std::min(c[0], cubicValue(c, T));
  // c'(t) = c1 + 2 c2 t + 3 c3 t^2
  const double A = 3.0 * c[3], B = 2.0 * c[2], C = c[1];
  auto consider = [&](double t) {
    if (t > 0.0 && t < T) m = std::min(m, cubicValue(c, t));
  };
  const double scale = std::abs(A) * T + std::abs(B);
  if (std::abs(A) * T <= 1e-14 * (scale + std::abs(C))) {
    if (B != 0.0) consider(-C / B);
  } else {
    const double disc = B * B - 4.0 * A * C;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      const double q = -0.5 * (B + (B >= 0 ? sq : -sq));
      if (q != 0.0) consider(C / q);
      consider(q / A);
    }
  }
  return m;
}

/// Exact integral of the cubic over [0, T].
inline double cubicIntegral(const std::array<double, 4>& c, double T) {
  return T * (c[0] + T * (c[1] / 2.0 + T * (c[2] / 3.0 + T * c[3] / 4.0)));
}

/// Gathers the 8 corner values of a piece through value(i, j, k).
template <class V>
void pieceCorners(const TrilinearPiece& p, V&& value, double out[8]) {
  for (int c = 0; c < 8; ++c)
    out[c] = value((c & 1) ? p.i1[0] : p.i0[0], (c & 2) ? p.i1[1] : p.i0[1],
                   (c & 4) ? p.i1[2] : p.i0[2]);
}

}  // namespace detail
}  // namespace cinechaser
