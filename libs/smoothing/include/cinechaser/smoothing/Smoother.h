#pragma once
#include <cinechaser/smoothing/SmootherInput.h>
#include <cinechaser/smoothing/SmootherOptions.h>
#include <cinechaser/smoothing/SmootherResult.h>

namespace cinechaser {

/// Smooth planner (paper §V, eq. (9)): the piecewise Bezier curve of degree K minimising
/// integral |x'''|^2 + lambda * sum_k |x(t_k) - v_k|^2 subject to the initial state,
/// C2 (or C3) continuity at the knots and every control point of piece k inside box k
/// (so the continuous curve is inside, by the convex hull), solved with Ceres; then the
/// speed/acceleration limits and the yaw. Throws std::invalid_argument if the sizes disagree
/// (knots.size() != boxes.size() + 1, viewpoints.size() != boxes.size(), no box) or if the
/// options break their rules; bad data gives a status.
SmootherResult smooth(const SmootherInput& input, const SmootherOptions& options);

}  // namespace cinechaser
