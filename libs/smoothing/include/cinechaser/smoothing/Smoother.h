#pragma once
#include <cinechaser/smoothing/SmootherInput.h>
#include <cinechaser/smoothing/SmootherOptions.h>
#include <cinechaser/smoothing/SmootherResult.h>
#include <Eigen/Core>

#include <array>

namespace cinechaser {

/// Smooth planner (paper §V, eq. (9)): the piecewise Bezier curve of degree K minimising
/// integral |x'''|^2 + lambda * sum_k |x(t_k) - v_k|^2 subject to the initial state,
/// C2 (or C3) continuity at the knots and every control point of piece k inside box k
/// (so the continuous curve is inside, by the convex hull), solved with Ceres; then the
/// speed/acceleration limits and the yaw. Bad data gives a status. Throws ConfigError (from
/// options.validate("smoother")) when the options break a rule, and std::invalid_argument if
/// the sizes disagree (knots.size() != boxes.size() + 1, viewpoints.size() != boxes.size(), no
/// box).
SmootherResult smooth(const SmootherInput& input, const SmootherOptions& options);

/// The control points P0, P1, P2 of the first Bezier piece (degree K, duration T1 [s]) that
/// the initial state fixes: P0 = x0, P1 = x0 + T1/K v0, P2 = x0 + 2 T1/K v0 + T1^2/(K(K-1)) a0.
/// smooth() needs them inside box 1 (convex-hull condition), else kInfeasible.
std::array<Eigen::Vector3d, 3> initialControlPoints(const Eigen::Vector3d& x0,
                                                    const Eigen::Vector3d& v0,
                                                    const Eigen::Vector3d& a0, double T1, int K);

}  // namespace cinechaser
