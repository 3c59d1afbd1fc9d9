#include "EsdfTransform.h"

#include <cinechaser/world/OccupancyGrid.h>

namespace cinechaser {
namespace esdf_detail {

void rowPass(const std::uint8_t* cells, int n, Sq* out) {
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
    out[i] = encode(occ, d == kNone ? kNone : d * d);
  }
}

void LineTransform::run(const Sq* in, int n, Sq* out) {
  if (site_.size() < static_cast<std::size_t>(n)) {
    site_.resize(n);
    f_.resize(n);
    g_.resize(n);
    zn_.resize(n);
    zd_.resize(n);
  }
  bool any_occ = false, any_free = false;
  for (int q = 0; q < n; ++q) (in[q] < 0 ? any_occ : any_free) = true;
  // Each pass reads the values of its own kind and only the signs of the other kind, and
  // writes only its own kind: in and out may alias.
  if (any_free) envelope(in, n, false, out);
  if (any_occ) envelope(in, n, true, out);
}

void LineTransform::envelope(const Sq* in, int n, bool target, Sq* out) {
  int* site = site_.data();
  std::int64_t *f = f_.data(), *g = g_.data(), *zn = zn_.data(), *zd = zd_.data();
  auto kindIs = [&](int q) { return (in[q] < 0) == target; };
  int k = -1;
  for (int q = 0; q < n; ++q) {
    std::int64_t fq;
    if (kindIs(q)) {
      const Sq m = magnitude(in[q]);
      if (m == kNone) continue;
      fq = m;
    } else {
      // A feature (value 0); inside a run of features only the ends can be nearest.
      if (!((q > 0 && kindIs(q - 1)) || (q + 1 < n && kindIs(q + 1)))) continue;
      fq = 0;
    }
    const std::int64_t gq = fq + static_cast<std::int64_t>(q) * q;
    // Intersection with parabola k at s = num / den (den > 0), kept as an exact fraction.
    std::int64_t num = 0, den = 1;
    while (k >= 0) {
      num = gq - g[k];
      den = 2 * static_cast<std::int64_t>(q - site[k]);
      // Pop parabola k when the new intersection lies at or before z[k] (z[0] = -inf).
      if (k > 0 && num * zd[k] <= zn[k] * den)
        --k;
      else
        break;
    }
    ++k;
    site[k] = q;
    f[k] = fq;
    g[k] = gq;
    zn[k] = num;
    zd[k] = den;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q)
      if (kindIs(q)) out[q] = encode(target, kNone);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    if (!kindIs(q)) continue;
    while (j < k && zn[j + 1] < static_cast<std::int64_t>(q) * zd[j + 1]) ++j;
    const std::int64_t dq = q - site[j];
    out[q] = encode(target, static_cast<Sq>(dq * dq + f[j]));
  }
}

void squaredSignedEdt(const GridGeometry& g, const std::vector<std::uint8_t>& cells,
                      std::vector<Sq>& field, int threads, std::vector<Sq>* after_row,
                      std::vector<Sq>* after_column) {
  const int nx = g.nx, ny = g.ny, nz = g.nz;
  field.resize(g.size());
  // Pass 1, along x (contiguous).
  parallelFor(nz, threads, [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k)
      for (int j = 0; j < ny; ++j)
        rowPass(cells.data() + g.index(0, j, k), nx, field.data() + g.index(0, j, k));
  });
  if (after_row) *after_row = field;
  // Pass 2, along y, one z-slice at a time (a column's cache lines serve its neighbours).
  if (ny > 1)
    parallelFor(nz, threads, [&](int k0, int k1) {
      LineTransform lt;
      std::vector<Sq> col(ny);
      for (int k = k0; k < k1; ++k)
        for (int i = 0; i < nx; ++i) {
          Sq* base = field.data() + g.index(i, 0, k);
          for (int j = 0; j < ny; ++j) col[j] = base[static_cast<std::size_t>(j) * nx];
          lt.run(col.data(), ny, col.data());
          for (int j = 0; j < ny; ++j) base[static_cast<std::size_t>(j) * nx] = col[j];
        }
    });
  if (after_column) *after_column = field;
  // Pass 3, along z, gathering one y-row block [k][i] at a time so that reads are contiguous.
  if (nz > 1)
    parallelFor(ny, threads, [&](int j0, int j1) {
      LineTransform lt;
      std::vector<Sq> block(static_cast<std::size_t>(nz) * nx);
      std::vector<Sq> col(nz);
      for (int j = j0; j < j1; ++j) {
        for (int k = 0; k < nz; ++k)
          std::copy_n(field.data() + g.index(0, j, k), nx,
                      block.data() + static_cast<std::size_t>(k) * nx);
        for (int i = 0; i < nx; ++i) {
          for (int k = 0; k < nz; ++k) col[k] = block[static_cast<std::size_t>(k) * nx + i];
          lt.run(col.data(), nz, col.data());
          for (int k = 0; k < nz; ++k) block[static_cast<std::size_t>(k) * nx + i] = col[k];
        }
        for (int k = 0; k < nz; ++k)
          std::copy_n(block.data() + static_cast<std::size_t>(k) * nx, nx,
                      field.data() + g.index(0, j, k));
      }
    });
}

}  // namespace esdf_detail
}  // namespace cinechaser
