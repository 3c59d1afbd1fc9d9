#include <cinechaser/world/IncrementalEsdf.h>

#include "EsdfTransform.h"

#include <algorithm>
#include <array>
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
  /// This range grown by r on both sides, within [0, n).
  Range grown(int r, int n) const {
    Range g;
    g.lo = static_cast<int>(std::max<long>(0, static_cast<long>(lo) - r));
    g.hi = static_cast<int>(std::min<long>(n - 1, static_cast<long>(hi) + r));
    return g;
  }
  int size() const { return hi - lo + 1; }
};

/// For the lines of one pass, over a box of lines (a, b): the range along the line of the cells
/// whose input changed.
class LineRanges {
 public:
  /// Empty ranges for the lines (a, b) with a in `as`, b in `bs`.
  void reset(const Range& as, const Range& bs) {
    a0_ = as.lo, b0_ = bs.lo, na_ = as.size();
    ranges_.assign(static_cast<std::size_t>(na_) * bs.size(), Range{});
  }
  Range& at(int a, int b) { return ranges_[static_cast<std::size_t>(b - b0_) * na_ + (a - a0_)]; }
  /// fn(a, b, range) for every line with a non-empty range, b outer.
  template <typename Fn>
  void forEach(Fn fn) const {
    for (std::size_t n = 0; n < ranges_.size(); ++n)
      if (!ranges_[n].empty())
        fn(a0_ + static_cast<int>(n % na_), b0_ + static_cast<int>(n / na_), ranges_[n]);
  }

 private:
  int a0_ = 0, b0_ = 0, na_ = 1;
  std::vector<Range> ranges_;
};

/// The buffers of one update, kept between updates: a scan's changes fill megabytes, which
/// fresh vectors would take from the kernel page by page at every update.
struct Scratch {
  LineRanges lines;
  std::vector<std::array<int, 3>> changed;  // the cells whose value changed in the last pass
  std::vector<Sq> line;
  esdf_detail::LineTransform lt;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

}  // namespace

IncrementalEsdf::IncrementalEsdf(OccupancyGrid grid, const EsdfOptions& options)
    : grid_(std::move(grid)), opts_(options) {
  esdf_ = Esdf::build(grid_, opts_, &row_, &column_, &sq_);
  limit_ = esdf_detail::squaredLimit(static_cast<float>(grid_.geometry().resolution),
                                     static_cast<float>(opts_.max_distance));
  radius_ = esdf_detail::limitRadius(limit_);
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
  const int nx = g.nx, ny = g.ny, nz = g.nz, r = radius_;
  const std::size_t slice = static_cast<std::size_t>(nx) * ny;
  const float res = static_cast<float>(g.resolution);
  const float cap = static_cast<float>(opts_.max_distance);
  Scratch& buffers = scratch();
  LineRanges& lines = buffers.lines;
  std::vector<std::array<int, 3>>& changed = buffers.changed;
  changed.clear();
  // The cells whose occupancy kind changed.
  Range bx, by, bz;
  for (const CellChange& c : changes) {
    const bool was = grid_.occupied(c.i, c.j, c.k);
    grid_.setCell(c.i, c.j, c.k, c.cell);
    if (was != (c.cell == OccupancyGrid::kOccupied)) {
      changed.push_back({c.i, c.j, c.k});
      bx.add(c.i), by.add(c.j), bz.add(c.k);
    }
  }
  if (changed.empty()) return st;
  std::vector<Sq>& line = buffers.line;
  line.resize(std::max({nx, ny, nz}));
  esdf_detail::LineTransform& lt = buffers.lt;

  // Each pass recomputes, on every line whose input changed over [lo, hi], the window
  // [lo - r, hi + r] where its output can change (a value within the limit comes from a site
  // within r cells), from the inputs over [lo - 2r, hi + 2r]; the changed outputs, and their
  // box, feed the next pass.
  const auto feed = [&](int a_axis, int b_axis, const Range* box) {
    lines.reset(box[a_axis], box[b_axis]);
    const int line_axis = 3 - a_axis - b_axis;
    for (const auto& c : changed) lines.at(c[a_axis], c[b_axis]).add(c[line_axis]);
    changed.clear();
  };

  // Pass 1: x-rows, keyed (j, k).
  {
    const Range box[3] = {bx, by, bz};
    feed(1, 2, box);
  }
  bx = by = bz = Range{};
  lines.forEach([&](int j, int k, const Range& in) {
    const Range out = in.grown(r, nx), read = in.grown(2 * r, nx);
    const std::size_t base = g.index(0, j, k);
    esdf_detail::rowPass(grid_.data().data() + base + read.lo, read.size(), line.data(), limit_);
    ++st.rows;
    st.row_cells += read.size();
    for (int i = out.lo; i <= out.hi; ++i)
      if (line[i - read.lo] != row_[base + i]) {
        row_[base + i] = line[i - read.lo];
        changed.push_back({i, j, k});
        bx.add(i), by.add(j), bz.add(k);
      }
  });
  if (changed.empty()) return st;

  // Pass 2: y-columns, keyed (i, k).
  {
    const Range box[3] = {bx, by, bz};
    feed(0, 2, box);
  }
  bx = by = bz = Range{};
  lines.forEach([&](int i, int k, const Range& in) {
    const Range out = in.grown(r, ny), read = in.grown(2 * r, ny);
    const std::size_t base = g.index(i, 0, k);
    for (int j = read.lo; j <= read.hi; ++j)
      line[j - read.lo] = row_[base + static_cast<std::size_t>(j) * nx];
    lt.run(line.data(), read.size(), line.data(), limit_);
    ++st.columns;
    st.column_cells += read.size();
    for (int j = out.lo; j <= out.hi; ++j) {
      Sq& v = column_[base + static_cast<std::size_t>(j) * nx];
      if (line[j - read.lo] != v) {
        v = line[j - read.lo];
        changed.push_back({i, j, k});
        bx.add(i), by.add(j), bz.add(k);
      }
    }
  });
  if (changed.empty()) return st;

  // Pass 3: z-pillars, keyed (i, j).
  {
    const Range box[3] = {bx, by, bz};
    feed(0, 1, box);
  }
  lines.forEach([&](int i, int j, const Range& in) {
    const Range out = in.grown(r, nz), read = in.grown(2 * r, nz);
    const std::size_t base = g.index(i, j, 0);
    for (int k = read.lo; k <= read.hi; ++k) line[k - read.lo] = column_[base + k * slice];
    lt.run(line.data(), read.size(), line.data(), limit_);
    ++st.pillars;
    st.pillar_cells += read.size();
    for (int k = out.lo; k <= out.hi; ++k) {
      const std::size_t idx = base + k * slice;
      const Sq v = line[k - read.lo];
      if (v != sq_[idx]) {
        if (esdf_detail::isOccupied(v) != esdf_detail::isOccupied(sq_[idx])) ++st.flipped_cells;
        sq_[idx] = v;
        const float d = esdf_detail::signedDistance(v, res, cap);
        if (d != esdf_.dist_[idx]) ++st.changed_cells;
        esdf_.dist_[idx] = d;
      }
    }
  });
  return st;
}

}  // namespace cinechaser
