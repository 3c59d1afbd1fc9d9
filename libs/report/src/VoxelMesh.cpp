#include <cinechaser/report/VoxelMesh.h>

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;

}  // namespace

VoxelMesh meshOccupiedVoxels(const OccupancyGrid& grid, int chunk_cells) {
  if (chunk_cells < 1)
    throw std::invalid_argument("meshOccupiedVoxels: chunk_cells = " + std::to_string(chunk_cells) +
                                " must be >= 1");
  const GridGeometry& g = grid.geometry();
  VoxelMesh mesh;
  mesh.geometry = g;
  if (g.empty()) return mesh;
  const std::uint8_t* occ = grid.data().data();
  const std::array<int, 3> n = {g.nx, g.ny, g.nz};
  const std::array<std::size_t, 3> stride = {1, static_cast<std::size_t>(g.nx),
                                             static_cast<std::size_t>(g.nx) * g.ny};
  const double res = g.resolution;
  const std::array<double, 3> origin = {g.min.x, g.min.y, g.min.z};
  struct Pending {
    VoxelQuad quad;
    std::size_t chunk;
  };
  std::vector<Pending> pending;
  const std::array<int, 3> nchunks = {(g.nx + chunk_cells - 1) / chunk_cells,
                                      (g.ny + chunk_cells - 1) / chunk_cells,
                                      (g.nz + chunk_cells - 1) / chunk_cells};
  std::vector<std::uint8_t> mask;
  for (int a = 0; a < 3; ++a) {
    const int du = (a + 1) % 3, dv = (a + 2) % 3;
    const int nu = n[du], nv = n[dv];
    mask.assign(static_cast<std::size_t>(nu) * nv, 0);
    for (const bool positive : {true, false}) {
      for (int c = 0; c < n[a]; ++c) {
        // The exposed faces of slice c towards +-a.
        const int beyond = positive ? c + 1 : c - 1;
        const bool edge = beyond < 0 || beyond >= n[a];
        bool any = false;
        for (int v = 0; v < nv; ++v) {
          const std::size_t row = c * stride[a] + v * stride[dv];
          std::uint8_t* m = &mask[static_cast<std::size_t>(v) * nu];
          for (int u = 0; u < nu; ++u) {
            const std::size_t idx = row + u * stride[du];
            const bool exposed = occ[idx] == OccupancyGrid::kOccupied &&
                                 (edge || occ[positive ? idx + stride[a] : idx - stride[a]] !=
                                              OccupancyGrid::kOccupied);
            m[u] = exposed;
            any = any || exposed;
          }
        }
        if (!any) continue;
        const double plane = origin[a] + (positive ? c + 1 : c) * res;
        for (int v = 0; v < nv; ++v) {
          std::uint8_t* m = &mask[static_cast<std::size_t>(v) * nu];
          for (int u = 0; u < nu; ++u) {
            if (!m[u]) continue;
            int w = 1;
            while (u + w < nu && m[u + w]) ++w;
            int h = 1;
            for (; v + h < nv; ++h) {
              const std::uint8_t* r = &mask[static_cast<std::size_t>(v + h) * nu + u];
              if (!std::all_of(r, r + w, [](std::uint8_t x) { return x != 0; })) break;
            }
            for (int y = 0; y < h; ++y)
              std::fill_n(&mask[static_cast<std::size_t>(v + y) * nu + u], w, 0);
            mesh.faces += static_cast<std::size_t>(w) * h;
            VoxelQuad q;
            q.axis = static_cast<std::uint8_t>(a);
            q.positive = positive;
            q.lo[a] = q.hi[a] = plane;
            q.lo[du] = origin[du] + u * res;
            q.hi[du] = origin[du] + (u + w) * res;
            q.lo[dv] = origin[dv] + v * res;
            q.hi[dv] = origin[dv] + (v + h) * res;
            std::array<int, 3> cell;
            cell[a] = c;
            cell[du] = u + w / 2;
            cell[dv] = v + h / 2;
            const std::size_t chunk =
                cell[0] / chunk_cells +
                nchunks[0] * (cell[1] / chunk_cells +
                              static_cast<std::size_t>(nchunks[1]) * (cell[2] / chunk_cells));
            pending.push_back({q, chunk});
            u += w - 1;
          }
        }
      }
    }
  }
  std::stable_sort(pending.begin(), pending.end(),
                   [](const Pending& x, const Pending& y) { return x.chunk < y.chunk; });
  mesh.quads.reserve(pending.size());
  for (std::size_t i = 0; i < pending.size(); ++i) {
    const VoxelQuad& q = pending[i].quad;
    if (i == 0 || pending[i].chunk != pending[i - 1].chunk)
      mesh.chunks.push_back({q.lo, q.hi, i, i});
    VoxelMeshChunk& ch = mesh.chunks.back();
    ch.lo = {std::min(ch.lo.x, q.lo.x), std::min(ch.lo.y, q.lo.y), std::min(ch.lo.z, q.lo.z)};
    ch.hi = {std::max(ch.hi.x, q.hi.x), std::max(ch.hi.y, q.hi.y), std::max(ch.hi.z, q.hi.z)};
    ch.end = i + 1;
    mesh.quads.push_back(q);
  }
  return mesh;
}

}  // namespace cinechaser
