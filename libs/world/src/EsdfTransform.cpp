#include "EsdfTransform.h"

#include <cinechaser/world/OccupancyGrid.h>

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace cinechaser {
namespace esdf_detail {

void adviseHugePages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t(1) << 21;
  const std::uintptr_t b = reinterpret_cast<std::uintptr_t>(p), e = b + bytes;
  const std::uintptr_t lo = (b + kHuge - 1) & ~(kHuge - 1), hi = e & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advice only
#else
  (void)p;
  (void)bytes;
#endif
}

Sq squaredLimit(float resolution, float cap) {
  const auto below = [&](std::int64_t m) {
    return m < kNone && signedDistance(static_cast<Sq>(m), resolution, cap, cap) < cap;
  };
  const double guess =
      std::floor(static_cast<double>(cap) / resolution * (static_cast<double>(cap) / resolution));
  std::int64_t m = static_cast<std::int64_t>(std::min(guess, static_cast<double>(kNone - 1)));
  // signedDistance is non-decreasing in m, so the values below the cap are a prefix [0, m].
  while (m > 0 && !below(m)) --m;
  while (below(m + 1)) ++m;
  return static_cast<Sq>(m);
}

int limitRadius(Sq limit) {
  std::int64_t r = static_cast<std::int64_t>(std::sqrt(static_cast<double>(limit)));
  while (r * r > limit) --r;
  while ((r + 1) * (r + 1) <= limit) ++r;
  return static_cast<int>(r);
}

Caps::Caps(float resolution_, float outside_, float inside_)
    : resolution(resolution_),
      outside(outside_),
      inside(inside_),
      free_limit(squaredLimit(resolution_, outside_)),
      occupied_limit(squaredLimit(resolution_, inside_)),
      free_radius(limitRadius(free_limit)),
      occupied_radius(limitRadius(occupied_limit)) {}

void rowPass(const std::uint8_t* cells, int n, Sq* out, const Caps& caps) {
  // A row of one kind has no cell of the other kind (the sky, the ground slab).
  const bool first = cells[0] == OccupancyGrid::kOccupied;
  int i0 = 1;
  while (i0 < n && (cells[i0] == OccupancyGrid::kOccupied) == first) ++i0;
  if (i0 == n) {
    std::fill(out, out + n, encode(first, kNone));
    return;
  }
  // Forward scan: plain distances to the last cell of the other kind on the left.
  int last_occ = -1, last_free = -1;
  for (int i = 0; i < n; ++i) {
    const bool occ = cells[i] == OccupancyGrid::kOccupied;
    (occ ? last_occ : last_free) = i;
    const int other = occ ? last_free : last_occ;
    out[i] = other >= 0 ? i - other : kNone;
  }
  // Backward scan: the nearer of the two sides, squared and encoded.
  last_occ = last_free = -1;
  for (int i = n - 1; i >= 0; --i) {
    const bool occ = cells[i] == OccupancyGrid::kOccupied;
    (occ ? last_occ : last_free) = i;
    const int other = occ ? last_free : last_occ;
    Sq d = out[i];
    if (other >= 0) d = std::min(d, other - i);
    out[i] = encode(
        occ, d == kNone || d * static_cast<std::int64_t>(d) > caps.limit(occ) ? kNone : d * d);
  }
}

/// Adds the parabola of (q, f) to the envelope p[0..top] (sites in increasing order).
inline void LineTransform::push(Parabola* p, int& top, int q, std::int64_t f) {
  const std::int64_t g = f + static_cast<std::int64_t>(q) * q;
  int k = top;
  if (k < 0) {
    p[0].site = q;
    p[0].g = g;
    p[0].f = f;
    top = 0;
    return;
  }
  // Intersection with parabola k at s = num / den, an exact fraction; parabola k is popped
  // while s lies at or before where k starts (z[0] = -inf).
  std::int64_t num, den;
  for (;;) {
    num = g - p[k].g;
    den = 2 * static_cast<std::int64_t>(q - p[k].site);
    if (k == 0 || num * p[k].zd > p[k].zn * den) break;
    --k;
  }
  ++k;
  p[k].site = q;
  p[k].g = g;
  p[k].f = f;
  p[k].zn = num;
  p[k].zd = den;
  top = k;
}

/// The envelope p[0..top] at q; j is the parabola found for the previous (smaller) q.
inline Sq LineTransform::at(const Parabola* p, int top, int& j, int q) {
  while (j < top && p[j + 1].zn < static_cast<std::int64_t>(q) * p[j + 1].zd) ++j;
  const std::int64_t dq = q - p[j].site;
  return static_cast<Sq>(dq * dq + p[j].f);
}

void LineTransform::run(const Sq* in, int n, Sq* out, const Caps& caps, int lo, int hi) {
  if (static_cast<int>(free_.size()) < n) {
    free_.resize(n);
    occupied_.resize(n);
  }
  Parabola* pf = free_.data();
  Parabola* po = occupied_.data();
  // Both envelopes in one scan: pf for the free cells' transform, po for the occupied
  // cells'. A cell is a site of its own kind's envelope with its value so far, and a site
  // (value 0) of the other kind's envelope when it touches a cell of that kind.
  int tf = -1, to = -1;
  for (int q = 0; q < n; ++q) {
    const Sq v = in[q];
    const bool touches_other = (q > 0 && (in[q - 1] ^ v) < 0) || (q + 1 < n && (in[q + 1] ^ v) < 0);
    if (v >= 0) {
      if (v != kNone) push(pf, tf, q, v);
      if (touches_other) push(po, to, q, 0);
    } else {
      const Sq m = -1 - v;
      if (m != kNone) push(po, to, q, m);
      if (touches_other) push(pf, tf, q, 0);
    }
  }
  // Each cell reads the envelope of its kind. Only signs of `in` are read from here on, and
  // out keeps them, so in and out may alias.
  // They are read run by run: over a run of one kind the envelope, its limit and the encoding
  // stay the same.
  int jf = 0, jo = 0;
  for (int q = lo; q <= hi;) {
    const bool occ = in[q] < 0;
    int e = q;
    while (e < hi && (in[e + 1] < 0) == occ) ++e;
    const Parabola* p = occ ? po : pf;
    const int top = occ ? to : tf;
    int& j = occ ? jo : jf;
    const Sq limit = caps.limit(occ);
    if (top < 0) {
      std::fill(out + q, out + e + 1, encode(occ, kNone));
    } else if (occ) {
      for (int r = q; r <= e; ++r) {
        const Sq m = at(p, top, j, r);
        out[r] = -1 - (m > limit ? kNone : m);
      }
    } else {
      for (int r = q; r <= e; ++r) {
        const Sq m = at(p, top, j, r);
        out[r] = m > limit ? kNone : m;
      }
    }
    q = e + 1;
  }
}

void squaredSignedEdt(const GridGeometry& g, const std::vector<std::uint8_t>& cells,
                      std::vector<Sq>& field, int threads, std::vector<Sq>* after_row,
                      std::vector<Sq>* after_column, bool keep_squared, float* distance,
                      const Caps& caps) {
  const int nx = g.nx, ny = g.ny, nz = g.nz;
  resizeHuge(field, g.size());
  // Pass 1, along x (contiguous).
  parallelFor(nz, threads, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < ny; ++j)
        rowPass(cells.data() + g.index(0, j, k), nx, field.data() + g.index(0, j, k), caps);
  });
  if (after_row) {
    resizeHuge(*after_row, field.size());
    std::copy(field.begin(), field.end(), after_row->begin());
  }
  // Pass 2, along y, one z-slice at a time (a column's cache lines serve its neighbours).
  if (ny > 1)
    parallelFor(nz, threads, [&](int k0, int k1) {
      LineTransform lt;
      std::vector<Sq> col(ny);
      for (int k = k0; k < k1; ++k)
        for (int i = 0; i < nx; ++i) {
          Sq* base = field.data() + g.index(i, 0, k);
          for (int j = 0; j < ny; ++j) col[j] = base[static_cast<std::size_t>(j) * nx];
          lt.run(col.data(), ny, col.data(), caps);
          for (int j = 0; j < ny; ++j) base[static_cast<std::size_t>(j) * nx] = col[j];
        }
    });
  if (after_column) {
    resizeHuge(*after_column, field.size());
    std::copy(field.begin(), field.end(), after_column->begin());
  }
  // Pass 3, along z: the z-lines of one y-row touch the same nz cache lines one after the
  // other, so they are gathered straight from the field.
  const std::size_t slice = static_cast<std::size_t>(nx) * ny;
  auto finish = [&](std::size_t idx, Sq v) {
    if (keep_squared) field[idx] = v;
    if (distance) distance[idx] = signedDistance(v, caps.resolution, caps.outside, caps.inside);
  };
  if (nz > 1) {
    parallelFor(ny, threads, [&](int j0, int j1) {
      LineTransform lt;
      std::vector<Sq> col(nz);
      for (int j = j0; j < j1; ++j)
        for (int i = 0; i < nx; ++i) {
          const std::size_t base = g.index(i, j, 0);
          for (int k = 0; k < nz; ++k) col[k] = field[base + k * slice];
          lt.run(col.data(), nz, col.data(), caps);
          for (int k = 0; k < nz; ++k) finish(base + k * slice, col[k]);
        }
    });
  } else if (distance) {
    for (std::size_t idx = 0; idx < field.size(); ++idx) finish(idx, field[idx]);
  }
}

}  // namespace esdf_detail
}  // namespace cinechaser
