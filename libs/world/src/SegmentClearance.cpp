#include <cinechaser/world/SegmentClearance.h>

#include <cinechaser/world/TrilinearSegment.h>

#include <cmath>
#include <limits>
#include <vector>

namespace cinechaser {
namespace {

constexpr double kSqrt3 = 1.7320508075688772;
// Float storage of the ESDF and double rounding: margins below this are treated as zero.
constexpr double kRoundingSlack = 1e-6;

double phiAt(const Esdf& esdf, const Eigen::Vector3d& p) {
  const double q[3] = {p.x(), p.y(), p.z()};
  return esdf.distance<double>(q);
}

}  // namespace

double segmentMinDistance(const Esdf& esdf, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  std::vector<double> breaks;
  double m = std::numeric_limits<double>::infinity();
  detail::forEachTrilinearPiece(
      esdf.geometry(), a, b, breaks, [&](const detail::TrilinearPiece& p) {
        double v[8];
        detail::pieceCorners(
            p, [&](int i, int j, int k) { return static_cast<double>(esdf.cellDistance(i, j, k)); },
            v);
        m = std::min(m, detail::cubicMin(detail::pieceCubic(p, v), p.s1 - p.s0));
      });
  return m;
}

double esdfLipschitz(const Esdf& esdf, double level) {
  return level > kSqrt3 * esdf.geometry().resolution ? kSqrt3 : 2.0 * kSqrt3;
}

bool segmentIsClear(const Esdf& esdf, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                    double phi_a, double phi_b, ClearanceStats* stats) {
  if (std::isnan(phi_a)) phi_a = phiAt(esdf, a);
  if (std::isnan(phi_b)) phi_b = phiAt(esdf, b);
  if (phi_a < r || phi_b < r) return false;
  const double L = esdfLipschitz(esdf, r);
  const double len = (b - a).norm();
  // Depth-limited bisection: [s0, s1] is clear when the balls of radius (phi - r) / L around
  // its two ends cover it (phi >= r along any path of length < (phi(x) - r) / L from x).
  struct Interval {
    double s0, s1, f0, f1;
    int depth;
  };
  constexpr int kMaxDepth = 3;
  Interval stack[kMaxDepth + 2];
  int top = 0;
  stack[top++] = {0.0, 1.0, phi_a, phi_b, 0};
  bool need_exact = false;
  while (top > 0 && !need_exact) {
    const Interval iv = stack[--top];
    if ((iv.f0 - r) + (iv.f1 - r) >= L * (iv.s1 - iv.s0) * len + kRoundingSlack) continue;
    if (iv.depth >= kMaxDepth) {
      need_exact = true;
      break;
    }
    const double sm = 0.5 * (iv.s0 + iv.s1);
    const double fm = phiAt(esdf, a + sm * (b - a));
    if (fm < r) return false;
    stack[top++] = {iv.s0, sm, iv.f0, fm, iv.depth + 1};
    stack[top++] = {sm, iv.s1, fm, iv.f1, iv.depth + 1};
  }
  if (!need_exact) {
    if (stats) ++stats->by_balls;
    return true;
  }
  if (stats) ++stats->by_exact;
  return segmentMinDistance(esdf, a, b) >= r;
}

BoxClearance certifyBoxClearance(const Esdf& esdf, const OrientedBox& box, double level,
                                 std::size_t max_evaluations) {
  BoxClearance out;
  const double L = esdfLipschitz(esdf, level);
  struct Cell {
    Eigen::Vector3d c, h;  // local centre and half extents
  };
  std::vector<Cell> stack;
  stack.push_back({Eigen::Vector3d::Zero(), box.half_extents.cwiseMax(0.0)});
  double lb = std::numeric_limits<double>::infinity();
  while (!stack.empty()) {
    const Cell cell = stack.back();
    stack.pop_back();
    const double v = phiAt(esdf, box.fromLocal(cell.c));
    ++out.evaluations;
    const double bound = v - L * cell.h.norm();
    if (bound >= level) {
      lb = std::min(lb, bound);
      continue;
    }
    if (v < level) {
      out.witness = v;
      return out;
    }
    if (out.evaluations >= max_evaluations) {
      out.witness = bound;
      return out;
    }
    int ax = 0;
    cell.h.maxCoeff(&ax);
    Eigen::Vector3d h = cell.h;
    h[ax] *= 0.5;
    Eigen::Vector3d off = Eigen::Vector3d::Zero();
    off[ax] = h[ax];
    stack.push_back({cell.c - off, h});
    stack.push_back({cell.c + off, h});
  }
  out.certified = true;
  out.lower_bound = lb;
  return out;
}

}  // namespace cinechaser
