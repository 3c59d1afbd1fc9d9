#pragma once
// A run from start to written folder: simulate a scenario, or replay a recorded sequence, then
// write everything it produced into `<out_dir>/<name>/`, all or nothing.
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/simulation/PlaybackRun.h>
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/simulation/RunVerdict.h>
#include <cinechaser/simulation/Simulator.h>

#include <optional>
#include <string>

namespace cinechaser {

/// What runScenario produced.
struct RunOutput {
  std::string name;
  std::string directory;  ///< where its files are
  RunRecord record;
  RunMetrics metrics;
  RunVerdict verdict;  ///< computeVerdict(record, metrics), also in metrics.json
};

/// Simulates `scenario` and writes into `<out_dir>/<name>/`: metrics.json, metrics.md,
/// metrics.csv, samples.csv, replans.csv, run.rawlog, topdown.png, timeplots.png,
/// config.ini (the merged configuration). The run folder is built under a temporary name and
/// renamed when complete, so it is either complete or absent.
RunOutput runScenario(const Scenario& scenario, const std::string& out_dir,
                      const ProgressCallback& progress = {});

/// File written next to writeRunOutputFolder's files by runPlayback.
inline constexpr const char* kPlaybackInfoFile = "playback.txt";

/// What runPlayback produced: what any run produces, and the predictor's evaluation.
struct PlaybackOutput : RunOutput {
  std::optional<PredictionEvaluation> prediction;  ///< when evaluated
  std::string prediction_note;                     ///< why it was not evaluated (else empty)
};

/// Replays `ps` and writes into `<out_dir>/<name>/`: the files of writeRunOutputFolder
/// (metrics.json with the simulator's keys, run.rawlog with the observations used, the drone
/// poses and every replan's plan, topdown.png, timeplots.png, ...), config.ini, playback.txt
/// (what was read) and, when [playback] evaluate_prediction, prediction.md / prediction.csv
/// (ADE/FDE at 1, 2, 4 s vs constant velocity over the observed path). The folder is built
/// under a temporary name and renamed when complete, so it is either complete or absent.
PlaybackOutput runPlayback(const PlaybackScenario& ps, const std::string& out_dir,
                           const ProgressCallback& progress = {});

/// playback.txt: the rawlog's content, what was kept and dropped, the map.
std::string playbackInfoText(const PlaybackScenario& ps);

}  // namespace cinechaser
