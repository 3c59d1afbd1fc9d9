#pragma once
#include <cinechaser/prediction/PredictionInput.h>
#include <cinechaser/prediction/PredictionOptions.h>
#include <cinechaser/prediction/PredictionResult.h>

namespace cinechaser {

/// Predicts the target's trajectory over (t, t+H] (paper §III): samples N_o observations,
/// advances g when an observation is within delta of it, solves eq. (1) with z_{N_T} = g by
/// the chosen solver, allots times at the observed mean speed (eq. 7) and interpolates (eq. 8).
/// When the path reaches g before t+H it continues through the next via-points (each a fixed
/// path point); after the last one it holds. Never throws on bad data (see PredictionStatus);
/// throws std::invalid_argument when input.esdf is null or empty, via_point_index exceeds
/// via_points.size(), or the options break a rule.
PredictionResult predictTarget(const PredictionInput& input, const PredictionOptions& options);

}  // namespace cinechaser
