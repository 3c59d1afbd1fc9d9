#include <cinechaser/world/SegmentClearance.h>

#include <cinechaser/world/TrilinearSegment.h>

#include <algorithm>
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

/// Box certification gives up on a piece whose half diagonal is below this times the ESDF
/// resolution.
constexpr double kMinPieceHalfDiagonal = 1e-6;

/// Smallest ESDF centre value among the cells whose trilinear stencil reaches the axis-aligned
/// box [lo, hi]: phi there is a convex combination of those values, so this bounds it below.
double gridMinimum(const Esdf& esdf, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const GridGeometry& g = esdf.geometry();
  const double mins[3] = {g.min.x, g.min.y, g.min.z};
  const int n[3] = {g.nx, g.ny, g.nz};
  int first[3], last[3];
  for (int a = 0; a < 3; ++a) {
    const double u0 = (lo[a] - mins[a]) / g.resolution - 0.5;
    const double u1 = (hi[a] - mins[a]) / g.resolution - 0.5;
    first[a] = static_cast<int>(std::clamp(std::floor(u0), 0.0, n[a] - 1.0));
    last[a] = static_cast<int>(std::clamp(std::floor(u1) + 1.0, 0.0, n[a] - 1.0));
  }
  double m = std::numeric_limits<double>::infinity();
  for (int k = first[2]; k <= last[2]; ++k)
    for (int j = first[1]; j <= last[1]; ++j) {
      const std::size_t row = g.index(0, j, k);
      for (int i = first[0]; i <= last[0]; ++i)
        m = std::min(m, static_cast<double>(esdf.cellDistanceAtIndex(row + i)));
    }
  return m;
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
  const Eigen::Matrix3d abs_axes = box.axes.cwiseAbs();
  const double smallest = kMinPieceHalfDiagonal * esdf.geometry().resolution;
  struct Cell {
    Eigen::Vector3d c, h;  // local centre and half extents
  };
  std::vector<Cell> stack;
  stack.push_back({Eigen::Vector3d::Zero(), box.half_extents.cwiseMax(0.0)});
  double lb = std::numeric_limits<double>::infinity();
  while (!stack.empty()) {
    const Cell cell = stack.back();
    stack.pop_back();
    const Eigen::Vector3d centre = box.fromLocal(cell.c);
    const double v = phiAt(esdf, centre);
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
    // The centre values that the points of the piece's axis-aligned hull interpolate.
    const Eigen::Vector3d reach = abs_axes * cell.h;
    const double grid = gridMinimum(esdf, centre - reach, centre + reach);
    if (grid >= level) {
      lb = std::min(lb, grid);
      continue;
    }
    // Where phi touches the level (e.g. halfway between a free and an occupied centre) the
    // Lipschitz bound never passes: such a piece would be halved down to denormal sizes
    // until the budget is spent.
    if (out.evaluations >= max_evaluations || cell.h.norm() < smallest) {
      out.witness = std::max(bound, grid);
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
