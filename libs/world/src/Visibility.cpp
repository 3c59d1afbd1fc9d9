#include <cinechaser/world/Visibility.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cinechaser {
namespace {

// Amanatides-Woo traversal of the segment a + t (b - a), t in [t_begin, t_end], over grid g.
// Boundary crossings are computed from the integer cell index (never accumulated), so every
// traversal of a segment, whatever the seeks in between, makes identical decisions.
class Dda {
 public:
  // Returns false when the segment misses the grid box.
  bool init(const GridGeometry& g, const mrpt::math::TPoint3D& a, const mrpt::math::TPoint3D& b) {
    g_ = &g;
    a_[0] = a.x, a_[1] = a.y, a_[2] = a.z;
    d_[0] = b.x - a.x, d_[1] = b.y - a.y, d_[2] = b.z - a.z;
    lo_[0] = g.min.x, lo_[1] = g.min.y, lo_[2] = g.min.z;
    n_[0] = g.nx, n_[1] = g.ny, n_[2] = g.nz;
    stride_[0] = 1;
    stride_[1] = g.nx;
    stride_[2] = static_cast<std::ptrdiff_t>(g.nx) * g.ny;
    res_ = g.resolution;
    t_begin_ = 0.0;
    t_end_ = 1.0;
    for (int ax = 0; ax < 3; ++ax) {
      const double hi = lo_[ax] + n_[ax] * res_;
      if (d_[ax] == 0.0) {
        if (a_[ax] < lo_[ax] || a_[ax] > hi) return false;
        step_[ax] = 0;
        continue;
      }
      step_[ax] = d_[ax] > 0 ? 1 : -1;
      const double inv = 1.0 / d_[ax];
      inv_d_[ax] = inv;
      double t0 = (lo_[ax] - a_[ax]) * inv;
      double t1 = (hi - a_[ax]) * inv;
      if (t0 > t1) std::swap(t0, t1);
      t_begin_ = std::max(t_begin_, t0);
      t_end_ = std::min(t_end_, t1);
    }
    return t_begin_ <= t_end_;
  }
  double tBegin() const { return t_begin_; }
  double tEnd() const { return t_end_; }
  // Positions the traversal at parameter t (within [t_begin, t_end]).
  void seek(double t) {
    idx_ = 0;
    for (int ax = 0; ax < 3; ++ax) {
      const double p = a_[ax] + t * d_[ax];
      cell_[ax] = std::clamp(static_cast<int>(std::floor((p - lo_[ax]) / res_)), 0, n_[ax] - 1);
      idx_ += cell_[ax] * stride_[ax];
      updateTMax(ax);
      t_max_[ax] = std::max(t_max_[ax], t);  // rounding must never step back
    }
    t_ = t;
  }
  std::size_t index() const { return static_cast<std::size_t>(idx_); }
  // Parameter at which the current voxel was entered (or seek point).
  double t() const { return t_; }
  // Moves to the next voxel; false when the segment ends.
  bool next() {
    int ax = 0;
    if (t_max_[1] < t_max_[ax]) ax = 1;
    if (t_max_[2] < t_max_[ax]) ax = 2;
    if (t_max_[ax] > t_end_) return false;
    cell_[ax] += step_[ax];
    if (cell_[ax] < 0 || cell_[ax] >= n_[ax]) return false;
    idx_ += step_[ax] * stride_[ax];
    t_ = std::max(t_, t_max_[ax]);
    updateTMax(ax);
    return true;
  }
  double length() const { return std::sqrt(d_[0] * d_[0] + d_[1] * d_[1] + d_[2] * d_[2]); }

 private:
  void updateTMax(int ax) {
    if (step_[ax] == 0) {
      t_max_[ax] = std::numeric_limits<double>::infinity();
      return;
    }
    // The boundary's offset is formed in metres first: exact enough even when |d| is tiny
    // (a near-axis-parallel ray), where (lo - a)/d + boundary*res/d would cancel badly.
    const int boundary = step_[ax] > 0 ? cell_[ax] + 1 : cell_[ax];
    t_max_[ax] = (lo_[ax] + boundary * res_ - a_[ax]) * inv_d_[ax];
  }

  const GridGeometry* g_ = nullptr;
  double a_[3], d_[3], lo_[3], inv_d_[3] = {0, 0, 0};
  double res_ = 1;
  int n_[3];
  std::ptrdiff_t stride_[3];
  std::ptrdiff_t idx_ = 0;
  double t_begin_ = 0, t_end_ = 1, t_ = 0;
  int cell_[3] = {0, 0, 0}, step_[3] = {0, 0, 0};
  double t_max_[3];
};

double missValue(const Esdf& esdf, const mrpt::math::TPoint3D& x_c) {
  return esdf.nearestCellDistance(x_c);
}

}  // namespace

std::vector<std::size_t> traverseVoxels(const GridGeometry& geom, const mrpt::math::TPoint3D& a,
                                        const mrpt::math::TPoint3D& b) {
  std::vector<std::size_t> out;
  Dda dda;
  if (!dda.init(geom, a, b)) return out;
  dda.seek(dda.tBegin());
  do {
    out.push_back(dda.index());
  } while (dda.next());
  return out;
}

double visibilityReference(const Esdf& esdf, const mrpt::math::TPoint3D& x_c,
                           const mrpt::math::TPoint3D& x_p) {
  Dda dda;
  if (!dda.init(esdf.geometry(), x_c, x_p)) return missValue(esdf, x_c);
  dda.seek(dda.tBegin());
  double m = std::numeric_limits<double>::infinity();
  do {
    m = std::min<double>(m, esdf.cellDistanceAtIndex(dda.index()));
  } while (dda.next());
  return m;
}

double visibility(const Esdf& esdf, const mrpt::math::TPoint3D& x_c,
                  const mrpt::math::TPoint3D& x_p) {
  Dda dda;
  if (!dda.init(esdf.geometry(), x_c, x_p)) return missValue(esdf, x_c);
  const double L = dda.length();
  const double slack = std::sqrt(3.0) * esdf.geometry().resolution;
  const double min_jump = 2.0 * esdf.geometry().resolution;
  dda.seek(dda.tBegin());
  double m = std::numeric_limits<double>::infinity();
  while (true) {
    const double d = esdf.cellDistanceAtIndex(dda.index());
    m = std::min(m, d);
    // Skip: voxels met within (d - m - sqrt(3) res) of the entry point have centres within
    // (d - m) of this centre, hence phi >= m (phi is 1-Lipschitz over free cells, m > 0).
    // Re-seeking costs about as much as a few plain steps: only jump over >= 2 voxels.
    const double jump = d - m - slack;
    if (m > 0 && jump > min_jump && L > 0) {
      const double t_new = dda.t() + jump / L;
      if (t_new >= dda.tEnd()) break;
      dda.seek(t_new);
      continue;
    }
    if (!dda.next()) break;
  }
  return m;
}

double VisibilityField::interpolate(const mrpt::math::TPoint3D& p) const {
  const GridGeometry& g = geometry;
  const double q[3] = {p.x, p.y, p.z};
  const double mins[3] = {g.min.x, g.min.y, g.min.z};
  const int n[3] = {g.nx, g.ny, g.nz};
  int i0[3], i1[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const double u = (q[a] - mins[a]) / g.resolution - 0.5;
    if (n[a] <= 1 || !(u > 0)) {
      i0[a] = 0, i1[a] = n[a] > 1 ? 1 : 0, t[a] = 0;
    } else if (u >= n[a] - 1) {
      i0[a] = n[a] - 2, i1[a] = n[a] - 1, t[a] = 1;
    } else {
      i0[a] = static_cast<int>(std::floor(u)), i1[a] = i0[a] + 1, t[a] = u - i0[a];
    }
  }
  double acc = 0;
  for (int c = 0; c < 8; ++c) {
    const int i = (c & 1) ? i1[0] : i0[0], j = (c & 2) ? i1[1] : i0[1], k = (c & 4) ? i1[2] : i0[2];
    const double w =
        ((c & 1) ? t[0] : 1 - t[0]) * ((c & 2) ? t[1] : 1 - t[1]) * ((c & 4) ? t[2] : 1 - t[2]);
    const double v = at(i, j, k);
    if (!std::isfinite(v)) {
      if (w > 0) return v;
      continue;
    }
    acc += w * v;
  }
  return acc;
}

VisibilityField computeVisibilityField(const Esdf& esdf, const mrpt::math::TPoint3D& target,
                                       const GridGeometry& local, double max_range) {
  VisibilityField f;
  f.geometry = local;
  f.target = target;
  f.psi.assign(local.size(), -std::numeric_limits<float>::infinity());
  const double r2 = max_range * max_range;
  for (int k = 0; k < local.nz; ++k)
    for (int j = 0; j < local.ny; ++j)
      for (int i = 0; i < local.nx; ++i) {
        const auto c = local.cellCenter(i, j, k);
        if ((c - target).sqrNorm() > r2) continue;
        f.psi[local.index(i, j, k)] = static_cast<float>(visibility(esdf, c, target));
      }
  return f;
}

}  // namespace cinechaser
