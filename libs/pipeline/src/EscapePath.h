#pragma once
// Escape from a start closer than r_safe to an obstacle (the pipeline's escape fallback).
#include <cinechaser/world/Esdf.h>

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace cinechaser {

/// Bounds of the escape search.
struct EscapeSearch {
  double step = 0.05;   ///< [m] spacing of the 26-connected lattice around the start
  double radius = 1.0;  ///< [m] the lattice spans this far from the start on every axis
  double level = 0.0;   ///< [m] phi >= level along the whole path
  double goal = 0.0;    ///< [m] the path ends at the first point with phi >= goal
  std::size_t max_expansions = 20000;  ///< the search gives up after this many lattice nodes
  /// If set, the end point must also pass this test (e.g. it sees the target).
  std::function<bool(const Eigen::Vector3d&)> accept;
};

/// Shortest path on the lattice from `start` to a point with phi >= goal (and `accept`ed) on
/// which phi >= level everywhere (every segment checked by segmentIsClear), then straightened:
/// each vertex is joined to the farthest later one whose chord keeps phi >= level. The path
/// may bend round corners where no straight line up the gradient exists. Empty when there is
/// none within the radius or max_expansions, or when phi(start) < level.
std::vector<Eigen::Vector3d> escapePath(const Esdf& esdf, const Eigen::Vector3d& start,
                                        const EscapeSearch& search);

}  // namespace cinechaser
