#include "ScanKeys.h"

#include <algorithm>
#include <tuple>

namespace cinechaser {
namespace online_detail {

namespace {

bool keyLess(const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
  return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]);
}

void sortUnique(std::vector<octomap::OcTreeKey>& keys) {
  std::sort(keys.begin(), keys.end(), keyLess);
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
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
  sortUnique(out_free_);
  sortUnique(out_occupied_);
  std::vector<octomap::OcTreeKey> free_only;
  free_only.reserve(out_free_.size());
  std::set_difference(out_free_.begin(), out_free_.end(), out_occupied_.begin(),
                      out_occupied_.end(), std::back_inserter(free_only), keyLess);
  out_free_.swap(free_only);
}

}  // namespace online_detail
}  // namespace cinechaser
