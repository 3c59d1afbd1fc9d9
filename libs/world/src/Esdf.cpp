#include <cinechaser/world/Esdf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace cinechaser {
namespace {

// Squared distances in cells^2 are integers: the whole transform runs in exact integer
// arithmetic (no rounding anywhere before the final square root).
using Sq = std::int32_t;
constexpr Sq kNone = std::numeric_limits<Sq>::max();  // no feature on the line (yet)

// Workspace for the 1D squared-distance transform (Felzenszwalb & Huttenlocher 2012):
// d[q] = min_p ( (q - p)^2 + f[p] ) over p with f[p] != kNone; kNone when there is none.
// Intersections s = num / den (den > 0) are kept as exact fractions.
struct Edt1d {
  std::vector<int> v;
  std::vector<std::int64_t> zn, zd;
  std::vector<Sq> d;
  void resize(int n) {
    v.resize(n);
    zn.resize(n + 1);
    zd.resize(n + 1);
    d.resize(n);
  }
  // f and out may alias: out is written from the internal buffer d.
  void run(const Sq* f, int n, Sq* out) {
    int k = -1;
    for (int q = 0; q < n; ++q) {
      if (f[q] == kNone) continue;
      const std::int64_t fq = std::int64_t(f[q]) + std::int64_t(q) * q;
      std::int64_t num = 0, den = 1;
      while (k >= 0) {
        const int p = v[k];
        num = fq - (std::int64_t(f[p]) + std::int64_t(p) * p);
        den = 2 * std::int64_t(q - p);
        // Pop parabola k when the new intersection lies at or before z[k] (z[0] = -inf).
        if (k > 0 && num * zd[k] <= zn[k] * den) {
          --k;
        } else {
          break;
        }
      }
      ++k;
      v[k] = q;
      zn[k] = num;
      zd[k] = den;
    }
    if (k < 0) {
      std::fill(out, out + n, kNone);
      return;
    }
    int j = 0;
    for (int q = 0; q < n; ++q) {
      while (j < k && zn[j + 1] < std::int64_t(q) * zd[j + 1]) ++j;
      const std::int64_t dq = q - v[j];
      d[q] = static_cast<Sq>(dq * dq + f[v[j]]);
    }
    std::copy(d.begin(), d.begin() + n, out);
  }
};

// Runs fn(begin, end) over [0, n) split into `threads` contiguous chunks.
template <typename Fn>
void parallelFor(int n, int threads, Fn fn) {
  threads = std::max(1, std::min(threads, n));
  if (threads == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    const int b = static_cast<int>(static_cast<long>(n) * t / threads);
    const int e = static_cast<int>(static_cast<long>(n) * (t + 1) / threads);
    pool.emplace_back([=] { fn(b, e); });
  }
  for (auto& th : pool) th.join();
}

// Squared distance (in cells^2) from every cell to the nearest cell where is_feature(cell).
template <typename IsFeature>
void squaredEdt(const GridGeometry& g, IsFeature is_feature, std::vector<Sq>& out, int threads) {
  const int nx = g.nx, ny = g.ny, nz = g.nz;
  out.assign(g.size(), kNone);
  // Pass 1, along x (contiguous): exact 1D distance by two scans.
  parallelFor(nz, threads, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < ny; ++j) {
        Sq* row = out.data() + g.index(0, j, k);
        const std::size_t base = g.index(0, j, k);
        int last = -1;
        for (int i = 0; i < nx; ++i) {
          if (is_feature(base + i)) last = i;
          if (last >= 0) row[i] = i - last;
        }
        last = -1;
        for (int i = nx - 1; i >= 0; --i) {
          if (is_feature(base + i)) last = i;
          if (last >= 0) row[i] = std::min(row[i], last - i);
        }
        for (int i = 0; i < nx; ++i)
          if (row[i] != kNone) row[i] *= row[i];
      }
  });
  // Pass 2, along y, one z-slice at a time (slice fits in cache).
  parallelFor(nz, threads, [&](int k0, int k1) {
    Edt1d edt;
    edt.resize(ny);
    std::vector<Sq> col(ny);
    for (int k = k0; k < k1; ++k)
      for (int i = 0; i < nx; ++i) {
        Sq* base = out.data() + g.index(i, 0, k);
        for (int j = 0; j < ny; ++j) col[j] = base[static_cast<std::size_t>(j) * nx];
        edt.run(col.data(), ny, col.data());
        for (int j = 0; j < ny; ++j) base[static_cast<std::size_t>(j) * nx] = col[j];
      }
  });
  // Pass 3, along z, gathering one y-row block [k][i] at a time so that reads are contiguous.
  parallelFor(ny, threads, [&](int j0, int j1) {
    Edt1d edt;
    edt.resize(nz);
    std::vector<Sq> block(static_cast<std::size_t>(nz) * nx);
    std::vector<Sq> col(nz);
    for (int j = j0; j < j1; ++j) {
      for (int k = 0; k < nz; ++k)
        std::copy_n(out.data() + g.index(0, j, k), nx,
                    block.data() + static_cast<std::size_t>(k) * nx);
      for (int i = 0; i < nx; ++i) {
        for (int k = 0; k < nz; ++k) col[k] = block[static_cast<std::size_t>(k) * nx + i];
        edt.run(col.data(), nz, col.data());
        for (int k = 0; k < nz; ++k) block[static_cast<std::size_t>(k) * nx + i] = col[k];
      }
      for (int k = 0; k < nz; ++k)
        std::copy_n(block.data() + static_cast<std::size_t>(k) * nx, nx,
                    out.data() + g.index(0, j, k));
    }
  });
}

}  // namespace

Esdf Esdf::compute(const OccupancyGrid& grid, const EsdfOptions& options) {
  if (!(options.max_distance > 0)) {
    std::ostringstream os;
    os << "Esdf::compute: max_distance must be > 0, got " << options.max_distance;
    throw std::invalid_argument(os.str());
  }
  const GridGeometry& g = grid.geometry();
  if (g.empty()) throw std::invalid_argument("Esdf::compute: empty grid");
  Esdf e;
  e.geom_ = g;
  const auto& cells = grid.data();
  const float res = static_cast<float>(g.resolution);
  const float cap = static_cast<float>(options.max_distance);
  const int threads = options.threads > 0
                          ? options.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));

  std::vector<Sq> to_occ;
  squaredEdt(
      g, [&](std::size_t idx) { return cells[idx] == OccupancyGrid::kOccupied; }, to_occ, threads);
  const std::size_t n_occ = grid.countOccupied();
  e.dist_.resize(g.size());
  if (n_occ == 0) {
    std::fill(e.dist_.begin(), e.dist_.end(), cap);
    return e;
  }
  std::vector<Sq> to_free;
  if (n_occ < g.size())
    squaredEdt(
        g, [&](std::size_t idx) { return cells[idx] != OccupancyGrid::kOccupied; }, to_free,
        threads);
  parallelFor(g.nz, threads, [&](int k0, int k1) {
    const std::size_t slice = static_cast<std::size_t>(g.nx) * g.ny;
    for (std::size_t idx = k0 * slice; idx < k1 * slice; ++idx) {
      if (cells[idx] == OccupancyGrid::kOccupied) {
        const Sq d = to_free.empty() ? kNone : to_free[idx];
        e.dist_[idx] = d == kNone ? -cap : -std::min(cap, std::sqrt(static_cast<float>(d)) * res);
      } else {
        const Sq d = to_occ[idx];
        e.dist_[idx] = d == kNone ? cap : std::min(cap, std::sqrt(static_cast<float>(d)) * res);
      }
    }
  });
  return e;
}

double Esdf::nearestCellDistance(const mrpt::math::TPoint3D& p) const {
  auto c = geom_.cellOf(p);
  c[0] = std::clamp(c[0], 0, geom_.nx - 1);
  c[1] = std::clamp(c[1], 0, geom_.ny - 1);
  c[2] = std::clamp(c[2], 0, geom_.nz - 1);
  return dist_[geom_.index(c[0], c[1], c[2])];
}

double Esdf::distanceAndGradient(const mrpt::math::TPoint3D& p, Eigen::Vector3d* gradient) const {
  // Forward-mode dual numbers with 3 partials, local to this function.
  struct Dual {
    double a;
    Eigen::Vector3d v;
    Dual(double x = 0) : a(x), v(Eigen::Vector3d::Zero()) {}
    Dual(double x, const Eigen::Vector3d& d) : a(x), v(d) {}
    Dual operator+(const Dual& o) const { return {a + o.a, v + o.v}; }
    Dual operator-(const Dual& o) const { return {a - o.a, v - o.v}; }
    Dual operator*(const Dual& o) const { return {a * o.a, a * o.v + o.a * v}; }
    Dual operator/(const Dual& o) const { return {a / o.a, (v * o.a - a * o.v) / (o.a * o.a)}; }
  };
  const Dual q[3] = {Dual(p.x, Eigen::Vector3d::UnitX()), Dual(p.y, Eigen::Vector3d::UnitY()),
                     Dual(p.z, Eigen::Vector3d::UnitZ())};
  const Dual r = distance<Dual>(q);
  if (gradient) *gradient = r.v;
  return r.a;
}

}  // namespace cinechaser
