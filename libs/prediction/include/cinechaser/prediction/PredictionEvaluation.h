#pragma once
// Accuracy of predictTarget on a recorded path: ADE/FDE against a constant-velocity forecast.
#include <cinechaser/core/Options.h>
#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/prediction/PredictionOptions.h>
#include <cinechaser/prediction/PredictionResult.h>
#include <cinechaser/world/Esdf.h>

#include <map>
#include <string>
#include <vector>

namespace cinechaser {

/// Options of the evaluation (INI section [prediction_eval]).
struct PredictionEvaluationOptions : public StageOptions {
  double prediction_period = 0.5;  ///< [s] time between two predictions
  double min_history = 3.0;        ///< [s] observed history before the first prediction
  double error_step = 0.1;         ///< [s] ADE samples the displacement error this often
  double bend_clearance = 0.0;     ///< [m] a case is "obstacle-bent" when the constant-velocity
                                   ///< forecast gets below this phi

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// How via-points are placed along a recorded path (INI section [via_points]), for a playback
/// with `via_points = auto` and for the evaluation of the predictor.
struct ViaPointPlacementOptions : public StageOptions {
  double spacing = 4.0;  ///< [m] a via-point at least every this much path length...
  double turn =
      45.0;  ///< [deg] ...and wherever the heading has turned this much since the last one

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// Via-points along a recorded path (its first point excluded, its last included): a new one
/// after every `spacing` of path length, or where the heading (over 0.5 m chords) has turned
/// by `turn_deg` since the last one.
std::vector<mrpt::math::TPoint3D> placeViaPoints(const TimedPoints& path, double spacing,
                                                 double turn_deg);
/// The same with the options' spacing and turn.
std::vector<mrpt::math::TPoint3D> placeViaPoints(const TimedPoints& path,
                                                 const ViaPointPlacementOptions& options);

/// Mean errors over the cases of one horizon and one subset.
struct HorizonErrors {
  double horizon = 0;  ///< [s]
  /// "all"; "turning" / "straight": the recorded direction over the horizon's last second is more /
  /// less than 30 deg off the observed velocity; "obstacle-bent": the constant-velocity forecast
  /// gets below phi = bend_clearance (cases may be in several subsets).
  std::string subset;
  std::size_t cases = 0;
  double ade = 0, fde = 0;        ///< [m] predictTarget
  double ade_cv = 0, fde_cv = 0;  ///< [m] constant velocity (last observation_spacing of motion)
};

struct PredictionEvaluation {
  std::vector<HorizonErrors> rows;
  std::size_t predictions = 0;
  std::map<std::string, std::size_t> statuses;  ///< toString(status) -> count
  double median_solve_ms = 0;                   ///< [ms] median wall-clock time of the solver
  double max_solve_ms = 0;                      ///< [ms] largest wall-clock time of the solver
};

/// Replays `path` as observations: every prediction_period after min_history, predicts from the
/// observations so far (feeding the via-point index back, as the planner loop does) and compares
/// with the recorded future over each horizon (<= options.horizon). Throws std::invalid_argument
/// for a path shorter than min_history plus the largest horizon, or a horizon outside (0, H].
PredictionEvaluation evaluatePredictions(const TimedPoints& path,
                                         const std::vector<mrpt::math::TPoint3D>& via_points,
                                         const Esdf& esdf, const PredictionOptions& options,
                                         const PredictionEvaluationOptions& eval_options,
                                         const std::vector<double>& horizons);

}  // namespace cinechaser
