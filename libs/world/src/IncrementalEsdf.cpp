#include <cinechaser/world/IncrementalEsdf.h>

#include "EsdfTransform.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

using esdf_detail::Sq;

namespace {

/// Inclusive index range grown point by point; empty while lo > hi.
struct Range {
  int lo = std::numeric_limits<int>::max(), hi = std::numeric_limits<int>::min();
  void add(int v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  bool empty() const { return lo > hi; }
};

}  // namespace

IncrementalEsdf::IncrementalEsdf(OccupancyGrid grid, const EsdfOptions& options)
    : grid_(std::move(grid)), opts_(options) {
  esdf_ = Esdf::build(grid_, opts_, &row_, &column_, &sq_);
}

EsdfUpdateStats IncrementalEsdf::update(const std::vector<CellChange>& changes) {
  const GridGeometry& g = grid_.geometry();
  for (std::size_t n = 0; n < changes.size(); ++n) {
    const CellChange& c = changes[n];
    if (!g.validCell(c.i, c.j, c.k) ||
        (c.cell != OccupancyGrid::kFree && c.cell != OccupancyGrid::kOccupied &&
         c.cell != OccupancyGrid::kUnknown)) {
      std::ostringstream os;
      os << "IncrementalEsdf::update: change " << n << " (cell " << c.i << "," << c.j << "," << c.k
         << ", state " << static_cast<int>(c.cell) << ") is outside the " << g.nx << "x" << g.ny
         << "x" << g.nz << " grid or not a cell state";
      throw std::invalid_argument(os.str());
    }
  }
  EsdfUpdateStats st;
  Range by, bz;  // rows (j, k) whose occupancy kind changed
  for (const CellChange& c : changes) {
    const bool was = grid_.occupied(c.i, c.j, c.k);
    grid_.setCell(c.i, c.j, c.k, c.cell);
    if (was != (c.cell == OccupancyGrid::kOccupied)) by.add(c.j), bz.add(c.k);
  }
  if (by.empty()) return st;
  const int nx = g.nx, ny = g.ny, nz = g.nz;
  const float res = static_cast<float>(g.resolution);
  const float cap = static_cast<float>(opts_.max_distance);
  std::vector<Sq> line(std::max({nx, ny, nz}));
  esdf_detail::LineTransform lt;

  // Pass 1: the x-rows through the changed box.
  Range rx;
  for (int k = bz.lo; k <= bz.hi; ++k)
    for (int j = by.lo; j <= by.hi; ++j) {
      const std::size_t base = g.index(0, j, k);
      esdf_detail::rowPass(grid_.data().data() + base, nx, line.data());
      ++st.rows;
      for (int i = 0; i < nx; ++i)
        if (line[i] != row_[base + i]) {
          row_[base + i] = line[i];
          rx.add(i);
        }
    }
  if (rx.empty()) return st;

  // Pass 2: the y-lines over the x-range where pass 1 changed, in the changed slices.
  Range cx, cy;
  for (int k = bz.lo; k <= bz.hi; ++k)
    for (int i = rx.lo; i <= rx.hi; ++i) {
      const std::size_t base = g.index(i, 0, k);
      for (int j = 0; j < ny; ++j) line[j] = row_[base + static_cast<std::size_t>(j) * nx];
      lt.run(line.data(), ny, line.data());
      ++st.columns;
      for (int j = 0; j < ny; ++j) {
        Sq& v = column_[base + static_cast<std::size_t>(j) * nx];
        if (line[j] != v) {
          v = line[j];
          cx.add(i), cy.add(j);
        }
      }
    }
  if (cx.empty()) return st;

  // Pass 3: the z-lines over the (x, y) range where pass 2 changed.
  const std::size_t slice = static_cast<std::size_t>(nx) * ny;
  for (int j = cy.lo; j <= cy.hi; ++j)
    for (int i = cx.lo; i <= cx.hi; ++i) {
      const std::size_t base = g.index(i, j, 0);
      for (int k = 0; k < nz; ++k) line[k] = column_[base + k * slice];
      lt.run(line.data(), nz, line.data());
      ++st.pillars;
      for (int k = 0; k < nz; ++k) {
        const std::size_t idx = base + k * slice;
        if (line[k] != sq_[idx]) {
          if (esdf_detail::isOccupied(line[k]) != esdf_detail::isOccupied(sq_[idx]))
            ++st.flipped_cells;
          sq_[idx] = line[k];
          const float d = esdf_detail::signedDistance(line[k], res, cap);
          if (d != esdf_.dist_[idx]) ++st.changed_cells;
          esdf_.dist_[idx] = d;
        }
      }
    }
  return st;
}

}  // namespace cinechaser
