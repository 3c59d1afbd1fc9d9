#include <cinechaser/report/VoxelMesh.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <string>

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;

std::uint64_t loadWord(const std::uint8_t* p) {
  std::uint64_t w;
  std::memcpy(&w, p, sizeof w);
  return w;
}

// Where a slice's mask row lies in the flags markExposed fills: slice c across `axis`, row v
// along the slice's second axis ((axis + 2) % 3), in the order the grid's memory is read.
std::size_t rowFlag(const GridGeometry& g, int axis, int c, int v) {
  const auto nx = static_cast<std::size_t>(g.nx), ny = static_cast<std::size_t>(g.ny);
  return axis == 0 ? v * nx + c : axis == 1 ? c * nx + v : c * ny + v;
}

// exposed[idx] = 1 where cell idx is occupied and its neighbour towards +-axis is not occupied or
// lies outside the grid, else 0; rows[rowFlag(g, axis, c, v)] = 1 where row v of slice c holds
// any. Loops over the grid in memory order that the compiler vectorises.
void markExposed(const std::uint8_t* occ, const GridGeometry& g, int axis, bool positive,
                 std::uint8_t* exposed, std::vector<std::uint8_t>* rows) {
  const auto nx = static_cast<std::size_t>(g.nx);
  const int n_axis = axis == 0 ? g.nx : axis == 1 ? g.ny : g.nz;
  rows->assign(g.size() / (axis == 0 ? g.ny : axis == 1 ? g.nz : g.nx), 0);
  constexpr std::uint8_t kOcc = OccupancyGrid::kOccupied;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j) {
      const std::size_t row = nx * (j + static_cast<std::size_t>(g.ny) * k);
      const std::uint8_t* o = occ + row;
      std::uint8_t* e = exposed + row;
      if (axis == 0) {
        // Along the row: the neighbour is the next (previous) cell, none past the row's end.
        if (positive) {
          for (std::size_t i = 0; i + 1 < nx; ++i) e[i] = (o[i] == kOcc) & (o[i + 1] != kOcc);
          e[nx - 1] = o[nx - 1] == kOcc;
        } else {
          for (std::size_t i = 1; i < nx; ++i) e[i] = (o[i] == kOcc) & (o[i - 1] != kOcc);
          e[0] = o[0] == kOcc;
        }
      } else {
        const int c = axis == 1 ? j : k, next = positive ? c + 1 : c - 1;
        if (next < 0 || next >= n_axis) {
          for (std::size_t i = 0; i < nx; ++i) e[i] = o[i] == kOcc;
        } else {
          const std::size_t step = axis == 1 ? nx : nx * g.ny;
          const std::uint8_t* beyond = positive ? o + step : o - step;
          for (std::size_t i = 0; i < nx; ++i) e[i] = (o[i] == kOcc) & (beyond[i] != kOcc);
        }
      }
      if (axis == 2) {  // row j of slice k is this memory row
        std::uint8_t found = 0;
        for (std::size_t i = 0; i < nx; ++i) found |= e[i];
        (*rows)[rowFlag(g, 2, k, j)] = found;
      } else {  // cell i is in row k of slice i (x), or in row i of slice j (y)
        std::uint8_t* r = &(*rows)[axis == 0 ? rowFlag(g, 0, 0, k) : rowFlag(g, 1, j, 0)];
        for (std::size_t i = 0; i < nx; ++i) r[i] |= e[i];
      }
    }
}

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
  // Per orientation, the exposed faces of the whole grid and which rows of which slices hold
  // any; only those rows are gathered into a slice's mask, which the meshing leaves all zero.
  std::vector<std::uint8_t> exposed(g.size()), rows, mask;
  for (int a = 0; a < 3; ++a) {
    const int du = (a + 1) % 3, dv = (a + 2) % 3;
    const int nu = n[du], nv = n[dv];
    mask.assign(static_cast<std::size_t>(nu) * nv, 0);
    for (const bool positive : {true, false}) {
      markExposed(occ, g, a, positive, exposed.data(), &rows);
      for (int c = 0; c < n[a]; ++c) {
        // The exposed faces of slice c towards +-a.
        int v_first = nv;
        for (int v = 0; v < nv; ++v) {
          if (!rows[rowFlag(g, a, c, v)]) continue;
          v_first = std::min(v_first, v);
          const std::uint8_t* e = &exposed[c * stride[a] + v * stride[dv]];
          std::uint8_t* m = &mask[static_cast<std::size_t>(v) * nu];
          if (stride[du] == 1)
            std::copy_n(e, nu, m);
          else
            for (int u = 0; u < nu; ++u) m[u] = e[u * stride[du]];
        }
        const double plane = origin[a] + (positive ? c + 1 : c) * res;
        for (int v = v_first; v < nv; ++v) {
          if (!rows[rowFlag(g, a, c, v)]) continue;  // (all zero)
          std::uint8_t* m = &mask[static_cast<std::size_t>(v) * nu];
          for (int u = 0; u < nu; ++u) {
            if (u + 8 <= nu && !(loadWord(m + u))) {  // eight empty cells at once
              u += 7;
              continue;
            }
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
