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
    a0_ = as.lo, b0_ = bs.lo, na_ = as.size(), nb_ = bs.size();
    ranges_.assign(static_cast<std::size_t>(na_) * nb_, Range{});
  }
  Range& at(int a, int b) { return ranges_[static_cast<std::size_t>(b - b0_) * na_ + (a - a0_)]; }
  /// fn(a, b, range) for every line with a non-empty range, b outer.
  template <typename Fn>
  void forEach(Fn fn) const {
    const Range* r = ranges_.data();
    for (int b = 0; b < nb_; ++b)
      for (int a = 0; a < na_; ++a, ++r)
        if (!r->empty()) fn(a0_ + a, b0_ + b, *r);
  }

 private:
  int a0_ = 0, b0_ = 0, na_ = 1, nb_ = 0;
  std::vector<Range> ranges_;
};

/// The part of one line a pass recomputes, its input having changed over `in`: an output of
/// kind K (occupied or free) comes from sites within caps.radius(K) of it, so it can change
/// only within that radius of `in`, and it is exact when the inputs within that radius of it
/// are read. Nor does it need a site beyond the nearest cell of the other kind on either side
/// (a site of value 0 there, nearer than any site behind it). `read` covers the inputs the
/// changeable outputs need: the smaller radius twice around `in`, and for the larger one, from
/// the outermost cells of its kind that can change, that radius or up to the end of their run.
struct LineWindow {
  Range in, read;
  int free_radius = 0, occupied_radius = 0;
  /// True when the output v at q (its sign the cell's kind) may have changed, and then it is
  /// exact.
  bool writes(int q, Sq v) const {
    if (free_radius == occupied_radius) return true;  // all of [lo(), hi()]
    const int r = esdf_detail::isOccupied(v) ? occupied_radius : free_radius;
    return q >= in.lo - r && q <= in.hi + r;
  }
  /// The outputs that may have changed lie in [lo(), hi()] (within read).
  int lo() const { return std::max(read.lo, in.lo - std::max(free_radius, occupied_radius)); }
  int hi() const { return std::min(read.hi, in.hi + std::max(free_radius, occupied_radius)); }
};

/// The LineWindow of a line of n cells; occupied(q) is the kind of the cell at q.
template <typename Occupied>
LineWindow lineWindow(const Range& in, int n, const esdf_detail::Caps& caps, Occupied occupied) {
  LineWindow w;
  w.in = in;
  w.free_radius = caps.free_radius;
  w.occupied_radius = caps.occupied_radius;
  const bool wide_kind = caps.occupied_radius > caps.free_radius;
  const int narrow = std::min(caps.free_radius, caps.occupied_radius);
  const int wide = std::max(caps.free_radius, caps.occupied_radius);
  w.read = in.grown(2 * narrow, n);
  if (wide == narrow) return w;
  const Range reach = in.grown(wide, n);
  // The outermost cell of the wide kind within `wide` of `in` extends the window to the cell
  // before its run or `wide` cells, whichever is nearer; the wide kind's cells farther in need
  // no more (their runs start no farther out). Its run starts at it unless it is at the end of
  // `reach`, so it extends the window only from there up to the window's end.
  for (int q = reach.lo; q <= std::min(reach.hi, w.read.lo); ++q)
    if (occupied(q) == wide_kind) {
      int b = q;
      while (b > std::max(0, q - wide) && occupied(b) == wide_kind) --b;
      w.read.lo = std::min(w.read.lo, b);
      break;
    }
  for (int q = reach.hi; q >= std::max(reach.lo, w.read.hi); --q)
    if (occupied(q) == wide_kind) {
      int b = q;
      while (b < std::min(n - 1, q + wide) && occupied(b) == wide_kind) ++b;
      w.read.hi = std::max(w.read.hi, b);
      break;
    }
  return w;
}

/// The buffers of one update, kept between updates: a scan's changes fill megabytes, which
/// fresh vectors would take from the kernel page by page at every update.
struct Scratch {
  LineRanges lines, next;                   // the lines of a pass and of the pass after it
  std::vector<std::array<int, 3>> flipped;  // the cells whose kind changed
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
  esdf_ = Esdf::build(grid_, opts_, &row_, &column_, nullptr);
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
  const int nx = g.nx, ny = g.ny, nz = g.nz;
  const std::size_t slice = static_cast<std::size_t>(nx) * ny;
  const esdf_detail::Caps caps(static_cast<float>(g.resolution),
                               static_cast<float>(opts_.max_distance),
                               static_cast<float>(opts_.insideCap()));
  const std::uint8_t* cells = grid_.data().data();
  const auto occupiedAt = [cells](std::size_t idx) {
    return cells[idx] == OccupancyGrid::kOccupied;
  };
  Scratch& buffers = scratch();
  LineRanges& lines = buffers.lines;
  LineRanges& next = buffers.next;
  // The cells whose occupancy kind changed.
  Range bx, by, bz;
  {
    std::vector<std::array<int, 3>>& flipped = buffers.flipped;
    flipped.clear();
    for (const CellChange& c : changes) {
      const bool was = grid_.occupied(c.i, c.j, c.k);
      grid_.setCell(c.i, c.j, c.k, c.cell);
      if (was != (c.cell == OccupancyGrid::kOccupied)) {
        flipped.push_back({c.i, c.j, c.k});
        bx.add(c.i), by.add(c.j), bz.add(c.k);
      }
    }
    if (flipped.empty()) return st;
    lines.reset(by, bz);
    for (const auto& c : flipped) lines.at(c[1], c[2]).add(c[0]);
  }
  std::vector<Sq>& line = buffers.line;
  line.resize(std::max({nx, ny, nz}));
  esdf_detail::LineTransform& lt = buffers.lt;
  const int reach = std::max(caps.free_radius, caps.occupied_radius);

  // The pass values carry the kind of their cell in their sign (pass 1 rewrites every flipped
  // cell's value), so passes 2 and 3 read the kinds from their input, not from the grid.
  // Each pass recomputes, on every line whose input changed over [lo, hi], the outputs that
  // can change (a value within its kind's limit comes from a site within that kind's radius r:
  // the outputs of that kind within [lo - r, hi + r]), from the inputs they need (LineWindow);
  // its changed outputs are added straight to the next pass's lines, over the box of lines
  // they can lie in (the pass's box grown by the larger radius along its lines).
  bool any = false;

  // Pass 1: x-rows, keyed (j, k); its changes feed the y-columns keyed (i, k).
  bx = bx.grown(reach, nx);
  next.reset(bx, bz);
  lines.forEach([&](int j, int k, const Range& in) {
    const std::size_t base = g.index(0, j, k);
    const LineWindow w = lineWindow(in, nx, caps, [&](int i) { return occupiedAt(base + i); });
    const Range& read = w.read;
    esdf_detail::rowPass(cells + base + read.lo, read.size(), line.data(), caps);
    ++st.rows;
    st.row_cells += read.size();
    for (int i = w.lo(); i <= w.hi(); ++i)
      if (line[i - read.lo] != row_[base + i] && w.writes(i, line[i - read.lo])) {
        row_[base + i] = line[i - read.lo];
        next.at(i, k).add(j);
        any = true;
      }
  });
  if (!any) return st;
  any = false;
  std::swap(lines, next);

  // Pass 2: y-columns, keyed (i, k); its changes feed the z-pillars keyed (i, j).
  by = by.grown(reach, ny);
  next.reset(bx, by);
  lines.forEach([&](int i, int k, const Range& in) {
    const std::size_t base = g.index(i, 0, k);
    const auto at = [&](int j) { return base + static_cast<std::size_t>(j) * nx; };
    const LineWindow w = lineWindow(in, ny, caps, [&](int j) { return row_[at(j)] < 0; });
    const Range& read = w.read;
    for (int j = read.lo; j <= read.hi; ++j) line[j - read.lo] = row_[at(j)];
    lt.run(line.data(), read.size(), line.data(), caps, w.lo() - read.lo, w.hi() - read.lo);
    ++st.columns;
    st.column_cells += read.size();
    for (int j = w.lo(); j <= w.hi(); ++j) {
      Sq& v = column_[at(j)];
      if (line[j - read.lo] != v && w.writes(j, line[j - read.lo])) {
        v = line[j - read.lo];
        next.at(i, j).add(k);
        any = true;
      }
    }
  });
  if (!any) return st;
  std::swap(lines, next);

  // Pass 3: z-pillars, keyed (i, j).
  lines.forEach([&](int i, int j, const Range& in) {
    const std::size_t base = g.index(i, j, 0);
    const LineWindow w =
        lineWindow(in, nz, caps, [&](int k) { return column_[base + k * slice] < 0; });
    const Range& read = w.read;
    for (int k = read.lo; k <= read.hi; ++k) line[k - read.lo] = column_[base + k * slice];
    lt.run(line.data(), read.size(), line.data(), caps, w.lo() - read.lo, w.hi() - read.lo);
    ++st.pillars;
    st.pillar_cells += read.size();
    for (int k = w.lo(); k <= w.hi(); ++k) {
      const std::size_t idx = base + k * slice;
      const Sq v = line[k - read.lo];
      if (!w.writes(k, v)) continue;
      // The distance is a function of the pass-3 value, and its sign is the cell's kind (a
      // distance is never 0), so the field itself tells what changed.
      const float d = esdf_detail::signedDistance(v, caps.resolution, caps.outside, caps.inside);
      float& old = esdf_.dist_[idx];
      if (d != old) {
        if ((d < 0) != (old < 0)) ++st.flipped_cells;
        ++st.changed_cells;
        old = d;
      }
    }
  });
  return st;
}

}  // namespace cinechaser
