#include <cinechaser/report/VoxelMesh.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;

// A face: the cell it bounds, the normal's axis and direction.
using Face = std::tuple<int, int, int, int, bool>;

// Brute force: every face of an occupied cell whose neighbour is free, unknown or outside.
std::map<Face, int> exposedFaces(const OccupancyGrid& grid) {
  const GridGeometry& g = grid.geometry();
  std::map<Face, int> out;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        if (!grid.occupied(i, j, k)) continue;
        for (int a = 0; a < 3; ++a)
          for (const bool positive : {true, false}) {
            int c[3] = {i, j, k};
            c[a] += positive ? 1 : -1;
            if (!g.validCell(c[0], c[1], c[2]) || !grid.occupied(c[0], c[1], c[2]))
              out[{i, j, k, a, positive}] = 0;
          }
      }
  return out;
}

// Counts how often the mesh covers each face (and fails on a face that is not exposed).
void coverFaces(const VoxelMesh& mesh, std::map<Face, int>* faces) {
  const GridGeometry& g = mesh.geometry;
  const double r = g.resolution;
  const double lo[3] = {g.min.x, g.min.y, g.min.z};
  for (const VoxelQuad& q : mesh.quads) {
    const int a = q.axis, du = (a + 1) % 3, dv = (a + 2) % 3;
    ASSERT_EQ(q.lo[a], q.hi[a]);
    const int plane = static_cast<int>(std::lround((q.lo[a] - lo[a]) / r));
    const int u0 = static_cast<int>(std::lround((q.lo[du] - lo[du]) / r)),
              u1 = static_cast<int>(std::lround((q.hi[du] - lo[du]) / r)),
              v0 = static_cast<int>(std::lround((q.lo[dv] - lo[dv]) / r)),
              v1 = static_cast<int>(std::lround((q.hi[dv] - lo[dv]) / r));
    ASSERT_LT(u0, u1);
    ASSERT_LT(v0, v1);
    for (int u = u0; u < u1; ++u)
      for (int v = v0; v < v1; ++v) {
        int c[3];
        c[a] = q.positive ? plane - 1 : plane;
        c[du] = u;
        c[dv] = v;
        const auto it = faces->find({c[0], c[1], c[2], a, q.positive});
        ASSERT_NE(it, faces->end()) << "quad covers a hidden face at " << c[0] << "," << c[1] << ","
                                    << c[2] << " axis " << a;
        ++it->second;
      }
  }
}

TEST(VoxelMesh, CoversEveryExposedFaceExactlyOnceOnRandomGrids) {
  std::mt19937 rng(7);
  for (const double density : {0.1, 0.4, 0.8}) {
    for (int trial = 0; trial < 3; ++trial) {
      OccupancyGrid grid(GridGeometry::covering({-0.3, 0.2, -1}, {1.0, 1.1, -0.3}, 0.1));
      std::bernoulli_distribution occupied(density), unknown(0.1);
      const GridGeometry& g = grid.geometry();
      for (std::size_t idx = 0; idx < g.size(); ++idx)
        grid.setCellAtIndex(idx, occupied(rng)  ? OccupancyGrid::kOccupied
                                 : unknown(rng) ? OccupancyGrid::kUnknown
                                                : OccupancyGrid::kFree);
      for (const int chunk : {1, 4, 32}) {
        const VoxelMesh mesh = meshOccupiedVoxels(grid, chunk);
        std::map<Face, int> faces = exposedFaces(grid);
        coverFaces(mesh, &faces);
        for (const auto& [face, count] : faces) ASSERT_EQ(count, 1) << "density " << density;
        EXPECT_EQ(mesh.faces, faces.size());
        EXPECT_LE(mesh.quads.size(), faces.size());
        // The chunks partition the quads and hold them in their boxes.
        std::size_t next = 0;
        for (const VoxelMeshChunk& ch : mesh.chunks) {
          EXPECT_EQ(ch.begin, next);
          EXPECT_LT(ch.begin, ch.end);
          next = ch.end;
          for (std::size_t i = ch.begin; i < ch.end; ++i)
            for (int a = 0; a < 3; ++a) {
              EXPECT_LE(ch.lo[a], mesh.quads[i].lo[a]);
              EXPECT_GE(ch.hi[a], mesh.quads[i].hi[a]);
            }
        }
        EXPECT_EQ(next, mesh.quads.size());
      }
    }
  }
}

TEST(VoxelMesh, CoversEveryExposedFaceOnGridsOneCellThick) {
  std::mt19937 rng(11);
  std::bernoulli_distribution occupied(0.6);
  for (const auto& [nx, ny, nz] :
       {std::tuple{1, 13, 7}, std::tuple{9, 1, 11}, std::tuple{12, 8, 1}, std::tuple{1, 1, 1}}) {
    // Cells of 0.1 m covering [0, n * 0.1 - 0.05] on each axis.
    OccupancyGrid grid(GridGeometry::covering(
        {0, 0, 0}, {0.1 * nx - 0.05, 0.1 * ny - 0.05, 0.1 * nz - 0.05}, 0.1));
    ASSERT_EQ(grid.geometry().nx, nx);
    ASSERT_EQ(grid.geometry().ny, ny);
    ASSERT_EQ(grid.geometry().nz, nz);
    for (std::size_t idx = 0; idx < grid.geometry().size(); ++idx)
      grid.setCellAtIndex(idx, occupied(rng) ? OccupancyGrid::kOccupied : OccupancyGrid::kFree);
    const VoxelMesh mesh = meshOccupiedVoxels(grid, 4);
    std::map<Face, int> faces = exposedFaces(grid);
    coverFaces(mesh, &faces);
    for (const auto& [face, count] : faces) ASSERT_EQ(count, 1);
    EXPECT_EQ(mesh.faces, faces.size());
  }
}

TEST(VoxelMesh, ABoxIsSixQuads) {
  OccupancyGrid grid(GridGeometry::covering({0, 0, 0}, {2, 2, 2}, 0.1));
  for (int k = 3; k < 7; ++k)
    for (int j = 2; j < 8; ++j)
      for (int i = 5; i < 15; ++i) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
  const VoxelMesh mesh = meshOccupiedVoxels(grid);
  ASSERT_EQ(mesh.quads.size(), 6u);
  EXPECT_EQ(mesh.faces, 2u * (10 * 6 + 6 * 4 + 10 * 4));
  for (const VoxelQuad& q : mesh.quads) {
    EXPECT_NEAR(q.positive ? q.hi[q.axis] : q.lo[q.axis],
                q.axis == 0   ? (q.positive ? 1.5 : 0.5)
                : q.axis == 1 ? (q.positive ? 0.8 : 0.2)
                              : (q.positive ? 0.7 : 0.3),
                1e-12);
  }
}

TEST(VoxelMesh, EmptyGridsGiveNoQuadsAndBadChunksAreRejected) {
  EXPECT_TRUE(meshOccupiedVoxels(OccupancyGrid()).quads.empty());
  const OccupancyGrid free(GridGeometry::covering({0, 0, 0}, {1, 1, 1}, 0.1));
  EXPECT_TRUE(meshOccupiedVoxels(free).quads.empty());
  EXPECT_THROW(meshOccupiedVoxels(free, 0), std::invalid_argument);
}

}  // namespace
}  // namespace cinechaser
