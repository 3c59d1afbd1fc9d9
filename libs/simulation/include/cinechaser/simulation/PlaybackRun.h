#pragma once
// Replaying a recorded sequence through the chase navigator, and its outputs (issue 7).
#include <cinechaser/pipeline/RunRecord.h>
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/simulation/PlaybackScenario.h>
#include <cinechaser/simulation/Simulator.h>

#include <optional>
#include <string>

namespace cinechaser {

/// Replays `ps` as it would run live: the drone is driven by a ChaseNavigator whose clock is
/// the rawlog's; each target observation is handed over at its own stamp and a navigation step
/// runs right then, and further steps run every [playback] dt until the last observation plus
/// `tail`. The drone follows its commanded reference exactly. Samples (every dt from the first
/// observation) hold the observed target path (observations joined linearly), psi on the
/// visibility field, phi on the collision field and the camera's FOV check.
RunRecord replay(const PlaybackScenario& ps, const ProgressCallback& progress = {});

/// File names written next to writeRunOutputFolder's files.
inline constexpr const char* kPredictionMarkdownFile = "prediction.md";
inline constexpr const char* kPredictionCsvFile = "prediction.csv";
inline constexpr const char* kPlaybackInfoFile = "playback.txt";

/// The prediction horizons [s] of the ADE/FDE evaluation.
inline const std::vector<double> kPredictionHorizons = {1.0, 2.0, 4.0};

/// What runPlayback produced.
struct PlaybackOutput {
  std::string name;
  std::string directory;  ///< where its files are
  RunRecord record;
  RunMetrics metrics;
  std::optional<PredictionEvaluation> prediction;  ///< when evaluated
  std::string prediction_note;                     ///< why it was not evaluated (else empty)
};

/// Markdown table of an ADE/FDE evaluation: horizon, subset, cases, ADE/FDE predictor vs CV.
std::string predictionMarkdown(const PredictionEvaluation& e);
/// The same as CSV (header "horizon_s,subset,cases,ade_m,ade_cv_m,fde_m,fde_cv_m").
std::string predictionCsv(const PredictionEvaluation& e);

/// Replays `ps` and writes into `<out_dir>/<name>/`: the files of writeRunOutputFolder
/// (metrics.json with the simulator's keys, run.rawlog with the observations used, the drone
/// poses and every replan's plan, topdown.png, timeplots.png, ...), config.ini, playback.txt
/// (what was read) and, when [playback] evaluate_prediction, prediction.md / prediction.csv
/// (ADE/FDE at 1, 2, 4 s vs constant velocity over the observed path). The folder is built
/// under a temporary name and renamed when complete, so it is either complete or absent.
PlaybackOutput runPlayback(const PlaybackScenario& ps, const std::string& out_dir,
                           const ProgressCallback& progress = {});

/// The prediction rows of subset "all" of several runs, one row per run and horizon:
/// Markdown "| run | horizon [s] | cases | ADE pred [m] | ADE CV [m] | FDE pred [m] | FDE CV [m] |"
/// (runs without an evaluation get one row with their note) and the same as CSV.
std::string predictionSummaryMarkdown(const std::vector<PlaybackOutput>& runs);
std::string predictionSummaryCsv(const std::vector<PlaybackOutput>& runs);

/// playback.txt: the rawlog's content, what was kept and dropped, the map.
std::string playbackInfoText(const PlaybackScenario& ps);

}  // namespace cinechaser
