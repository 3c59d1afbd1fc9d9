#include "ScanKeys.h"

#include <algorithm>

namespace cinechaser {
namespace online_detail {

namespace {

/// A key as one integer, ordered as (key[0], key[1], key[2]) lexicographically.
std::uint64_t packed(const octomap::OcTreeKey& k) {
  return static_cast<std::uint64_t>(k[0]) << 32 | static_cast<std::uint64_t>(k[1]) << 16 | k[2];
}

octomap::OcTreeKey unpacked(std::uint64_t v) {
  using K = octomap::key_type;
  return octomap::OcTreeKey(static_cast<K>(v >> 32), static_cast<K>(v >> 16), static_cast<K>(v));
}

/// The keys sorted, each once, as packed integers.
void sortUnique(const std::vector<octomap::OcTreeKey>& keys, std::vector<std::uint64_t>& out) {
  out.clear();
  for (const auto& k : keys) out.push_back(packed(k));
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

}  // namespace

KeyGrid::KeyGrid(const GridGeometry& geometry, const octomap::OcTree& tree) : g_(geometry) {
  const double h = 0.5 * g_.resolution;
  const octomap::OcTreeKey k0 = tree.coordToKey(g_.min.x + h, g_.min.y + h, g_.min.z + h);
  for (int a = 0; a < 3; ++a) off_[a] = static_cast<int>(k0[a]);
}

octomap::OcTreeKey KeyGrid::key(std::size_t idx) const {
  const std::size_t nx = static_cast<std::size_t>(g_.nx), ny = static_cast<std::size_t>(g_.ny);
  const int i = static_cast<int>(idx % nx), j = static_cast<int>(idx / nx % ny),
            k = static_cast<int>(idx / (nx * ny));
  using K = octomap::key_type;
  return octomap::OcTreeKey(static_cast<K>(i + off_[0]), static_cast<K>(j + off_[1]),
                            static_cast<K>(k + off_[2]));
}

ScanKeys::ScanKeys(const KeyGrid& grid) : grid_(grid), mark_(grid.geometry().size(), 0) {}

void ScanKeys::add(const octomap::OcTreeKey& key, std::uint8_t what) {
  std::size_t idx = 0;
  if (grid_.index(key, idx)) {
    if (mark_[idx] == 0) cells_.push_back(idx);
    mark_[idx] |= what;
  } else {
    (what == kOccupied ? out_occupied_ : out_free_).push_back(key);
  }
}

void ScanKeys::collect(const octomap::OcTree& tree, const octomap::Pointcloud& cloud,
                       const octomap::point3d& origin, double max_range) {
  for (std::size_t idx : cells_) mark_[idx] = 0;
  cells_.clear();
  out_free_.clear();
  out_occupied_.clear();
  for (std::size_t n = 0; n < cloud.size(); ++n) {
    const octomap::point3d& p = cloud[n];
    // The same arithmetic as computeUpdate (float points, the norm in double).
    if (max_range < 0.0 || (p - origin).norm() <= max_range) {
      if (tree.computeRayKeys(origin, p, ray_))
        for (const auto& key : ray_) add(key, kFree);
      octomap::OcTreeKey key;
      if (tree.coordToKeyChecked(p, key)) add(key, kOccupied);
    } else {
      const octomap::point3d direction = (p - origin).normalized();
      const octomap::point3d end = origin + direction * static_cast<float>(max_range);
      if (tree.computeRayKeys(origin, end, ray_))
        for (const auto& key : ray_) add(key, kFree);
    }
  }
  // Sorted as packed integers (cheaper to compare than the keys' three fields), the occupied
  // ones then taken out of the free ones.
  sortUnique(out_free_, packed_free_);
  sortUnique(out_occupied_, packed_occupied_);
  out_occupied_.clear();
  for (std::uint64_t v : packed_occupied_) out_occupied_.push_back(unpacked(v));
  out_free_.clear();
  auto occ = packed_occupied_.begin();
  for (std::uint64_t v : packed_free_) {
    while (occ != packed_occupied_.end() && *occ < v) ++occ;
    if (occ == packed_occupied_.end() || *occ != v) out_free_.push_back(unpacked(v));
  }
}

}  // namespace online_detail
}  // namespace cinechaser
