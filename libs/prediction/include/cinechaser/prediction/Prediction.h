#pragma once
#include <cinechaser/prediction/PredictionInput.h>
#include <cinechaser/prediction/PredictionOptions.h>
#include <cinechaser/prediction/PredictionResult.h>

namespace cinechaser {

/// Predicts the target's trajectory over (t, t+H] (paper §III): samples N_o observations,
/// advances g when an observation is within delta of it, solves eq. (1) with z_{N_T} = g by
/// the chosen solver, allots times at the observed mean speed (eq. 7) and interpolates (eq. 8).
/// When the path reaches g before t+H it continues through the next via-points (each a fixed
/// path point); after the last one it holds. Bad data is a status or a warning, never an
/// exception. Throws ConfigError (from options.validate("prediction")) when the options break
/// a rule, and std::invalid_argument when input.esdf is null or empty or via_point_index
/// exceeds via_points.size().
PredictionResult predictTarget(const PredictionInput& input, const PredictionOptions& options);

/// The via-point rule of Alg. 1: a target at `position` has reached `via_point` when it is
/// within delta = options.via_point_radius of it, measured horizontally (x, y) when
/// options.planar (a ground target: heights are ignored) and in 3-D otherwise. A non-finite
/// via-point is never reached.
bool viaPointReached(const mrpt::math::TPoint3D& position, const mrpt::math::TPoint3D& via_point,
                     const PredictionOptions& options);

/// The index of the current via-point g after an observation at `position`: from `index`,
/// advances past every via-point reached (viaPointReached), in order.
std::size_t advanceViaPoints(const mrpt::math::TPoint3D& position,
                             const std::vector<mrpt::math::TPoint3D>& via_points, std::size_t index,
                             const PredictionOptions& options);

}  // namespace cinechaser
