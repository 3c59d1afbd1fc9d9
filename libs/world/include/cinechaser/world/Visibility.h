#pragma once
#include <cinechaser/world/Esdf.h>

#include <vector>

namespace cinechaser {

/// Visibility metric psi(x_c; x_p) = min of phi along the segment x_c -> x_p (paper eq. 6),
/// taken over the exact set of voxels the segment crosses (Amanatides-Woo traversal),
/// using the voxel-centre values of phi. Hence psi <= 0 exactly when the line of sight
/// crosses an occupied voxel. The segment is clipped to the grid box; a segment that
/// misses the grid entirely gets phi of the voxel nearest to x_c.
/// Exactness-preserving acceleration: while the running minimum m is positive, the
/// traversal jumps over a stretch of length phi(c) - m - sqrt(3)*res, which (phi being a
/// distance among free cells) cannot contain a voxel below m.
double visibility(const Esdf& esdf, const mrpt::math::TPoint3D& x_c,
                  const mrpt::math::TPoint3D& x_p);

/// The same minimum by plain traversal of every voxel (reference for tests/benchmarks).
double visibilityReference(const Esdf& esdf, const mrpt::math::TPoint3D& x_c,
                           const mrpt::math::TPoint3D& x_p);

/// The voxels (linear indices, in order) crossed by the segment a->b clipped to the grid.
std::vector<std::size_t> traverseVoxels(const GridGeometry& geom, const mrpt::math::TPoint3D& a,
                                        const mrpt::math::TPoint3D& b);

/// psi for one target position over every cell centre of a local grid.
struct VisibilityField {
  GridGeometry geometry;  ///< the local grid (any resolution; need not align with the ESDF)
  mrpt::math::TPoint3D target{0, 0, 0};
  std::vector<float> psi;  ///< [m] psi(cell centre; target), indexed like geometry
  /// Trilinear interpolation of psi over cell centres (clamped outside).
  double interpolate(const mrpt::math::TPoint3D& p) const;
  float at(int i, int j, int k) const { return psi[geometry.index(i, j, k)]; }
};

/// Computes the field; cells whose centre is farther than `max_range` [m] from the
/// target get -infinity (not computed). Equal, cell by cell, to visibility().
VisibilityField computeVisibilityField(const Esdf& esdf, const mrpt::math::TPoint3D& target,
                                       const GridGeometry& local,
                                       double max_range = std::numeric_limits<double>::infinity());

}  // namespace cinechaser
