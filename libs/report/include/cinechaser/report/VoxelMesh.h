#pragma once
// The surface of a voxel grid's occupied cells as a few large rectangles (greedy meshing), built
// once per map for the onboard view's rasteriser.
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/math/TPoint3D.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cinechaser {

/// An axis-aligned rectangle of voxel faces, all facing the same way.
struct VoxelQuad {
  mrpt::math::TPoint3D lo, hi;  ///< [m] opposite corners; lo[axis] == hi[axis] is the face's plane
  std::uint8_t axis = 0;        ///< the normal's axis: x (0), y (1) or z (2)
  bool positive = true;         ///< the normal points towards +axis
};

/// Quads whose centres lie in one block of cells, and the box around them (for culling).
struct VoxelMeshChunk {
  mrpt::math::TPoint3D lo, hi;     ///< [m] box holding every quad of the chunk
  std::size_t begin = 0, end = 0;  ///< the chunk's quads: quads[begin, end)
};

/// The exposed faces of a grid's occupied cells: a face of an occupied cell is exposed when the
/// cell beyond it is not occupied or lies outside the grid (the distance field's obstacles are
/// the occupied cells, and nothing else).
struct VoxelMesh {
  GridGeometry geometry;               ///< of the grid meshed
  std::vector<VoxelQuad> quads;        ///< grouped by chunk
  std::vector<VoxelMeshChunk> chunks;  ///< non-empty chunks only
  std::size_t faces = 0;               ///< exposed voxel faces covered by the quads
};

/// Greedy meshing: in each slice of cell faces of one orientation, the exposed faces are covered
/// by maximal rectangles, row by row, each face exactly once. Quads are grouped into chunks of
/// `chunk_cells`^3 cells by their centres. Throws std::invalid_argument for chunk_cells < 1.
VoxelMesh meshOccupiedVoxels(const OccupancyGrid& grid, int chunk_cells = 32);

}  // namespace cinechaser
