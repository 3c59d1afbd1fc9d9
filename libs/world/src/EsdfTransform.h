#pragma once
// The exact separable signed EDT shared by Esdf::compute and IncrementalEsdf (internal).
//
// One int32 per cell carries both transforms. A free (or unknown) cell holds s = its squared
// distance in cells^2 to the nearest occupied cell found so far; an occupied cell holds
// -1 - s, s being its squared distance to the nearest non-occupied cell. This works because a
// cell is a feature of the transform it does not hold (its value there is 0 at every pass),
// so each cell needs only the other one. kNone marks "no such cell on the lines seen yet".
#include <cinechaser/world/GridGeometry.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace cinechaser {
namespace esdf_detail {

using Sq = std::int32_t;
constexpr Sq kNone = std::numeric_limits<Sq>::max();

inline bool isOccupied(Sq v) { return v < 0; }
/// Squared distance held by an encoded value (kNone stays kNone).
inline Sq magnitude(Sq v) { return v < 0 ? -1 - v : v; }
inline Sq encode(bool occupied, Sq s) { return occupied ? -1 - s : s; }
/// v with a squared distance above `limit` replaced by kNone of the same kind.
inline Sq truncated(Sq v, Sq limit) {
  return magnitude(v) > limit ? encode(isOccupied(v), kNone) : v;
}

/// [cells^2] the largest squared distance m whose signedDistance() is below the cap (all
/// larger ones give the cap), at most kNone - 1. Squared distances above it may be dropped
/// (set to kNone) after any pass without changing a final distance: a term of the minimum
/// above it stays above it.
Sq squaredLimit(float resolution, float cap);
/// [cells] the largest r with r * r <= limit: a site farther than r along a line cannot give
/// a value within the limit.
int limitRadius(Sq limit);

/// The caps of the two sides: the free cells' distances are capped at `outside`, the occupied
/// cells' at `inside`. Each kind drops its own squared distances above its own limit.
struct Caps {
  Caps(float resolution, float outside, float inside);
  float resolution, outside, inside;
  Sq free_limit, occupied_limit;     ///< [cells^2] squaredLimit() of each side
  int free_radius, occupied_radius;  ///< [cells] limitRadius() of each side
  Sq limit(bool occupied) const { return occupied ? occupied_limit : free_limit; }
  int radius(bool occupied) const { return occupied ? occupied_radius : free_radius; }
  /// v with a squared distance above its kind's limit replaced by kNone of the same kind.
  Sq truncate(bool occupied, Sq m) const {
    return encode(occupied, m > limit(occupied) ? kNone : m);
  }
};

/// Pass 1 along one x-row of OccupancyGrid cells: the exact 1D squared distance of every cell
/// to the nearest cell of the other kind (two scans), encoded, values above their kind's
/// limit as kNone.
void rowPass(const std::uint8_t* cells, int n, Sq* out, const Caps& caps);

/// Passes 2 and 3 along one line (contiguous buffers; in and out may alias): exact lower
/// envelope of parabolas (Felzenszwalb & Huttenlocher) in integer arithmetic, once for the
/// free cells of the line and once for its occupied ones. The features of one kind's
/// transform are the cells of the other kind (value 0) and the cells of its own kind (their
/// value so far); of a run of the other kind only the cells next to its ends can be nearest,
/// so a line costs about one transform, not two. Output values above their kind's limit
/// become kNone. Only out[lo, hi] is written (the whole line by default); every input of the
/// line is still read.
class LineTransform {
 public:
  void run(const Sq* in, int n, Sq* out, const Caps& caps) { run(in, n, out, caps, 0, n - 1); }
  void run(const Sq* in, int n, Sq* out, const Caps& caps, int lo, int hi);

 private:
  /// One parabola of a lower envelope: (q - site)^2 + f with g = f + site^2; it is the
  /// minimum from zn / zd (zd > 0) on.
  struct Parabola {
    std::int64_t g, f, zn, zd;
    int site;
  };
  static void push(Parabola* p, int& top, int q, std::int64_t f);
  static Sq at(const Parabola* p, int top, int& j, int q);
  std::vector<Parabola> free_, occupied_;  ///< the two envelopes
};

/// Squared-distance field over the whole grid: pass 1 along x, pass 2 along y, pass 3 along
/// z, `threads` workers. When `after_row` / `after_column` are not null they receive copies of
/// the pass-1 and pass-2 values. Pass 3 writes the final values into `field` when
/// keep_squared (else field is left with scratch values) and, when `distance` is not null,
/// signedDistance() of them into distance[0, g.size()). Every pass drops the values above
/// their kind's limit (caps).
void squaredSignedEdt(const GridGeometry& g, const std::vector<std::uint8_t>& cells,
                      std::vector<Sq>& field, int threads, std::vector<Sq>* after_row,
                      std::vector<Sq>* after_column, bool keep_squared, float* distance,
                      const Caps& caps);

/// [m] the signed distance of an encoded squared value, capped at `cap` (a free cell's) or
/// `inside_cap` (an occupied cell's).
inline float signedDistance(Sq v, float resolution, float cap, float inside_cap) {
  const Sq m = magnitude(v);
  const bool occupied = isOccupied(v);
  const float c = occupied ? inside_cap : cap;
  float d = std::sqrt(static_cast<float>(m)) * resolution;
  d = m == kNone || !(d < c) ? c : d;
  return occupied ? -d : d;
}

/// Runs fn(begin, end) over [0, n) split into `threads` contiguous chunks.
template <typename Fn>
void parallelFor(int n, int threads, Fn fn);

/// Asks the kernel to back [p, p + bytes) with transparent huge pages where it can (Linux
/// madvise; a no-op elsewhere). Call before the memory is first touched: on a virtual machine
/// a 4 KiB page fault can cost more than the transform's work on that page.
void adviseHugePages(void* p, std::size_t bytes);

/// v.resize(n), with fresh storage advised for huge pages when it must grow.
template <typename T>
void resizeHuge(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    adviseHugePages(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

}  // namespace esdf_detail
}  // namespace cinechaser

#include <algorithm>
#include <cmath>
#include <thread>

namespace cinechaser {
namespace esdf_detail {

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

}  // namespace esdf_detail
}  // namespace cinechaser
