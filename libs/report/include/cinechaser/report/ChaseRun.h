#pragma once
// A run from start to written folder: simulate a scenario, or replay a recorded sequence, then
// write everything it produced into `<out_dir>/<name>/`, all or nothing.
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/report/Footage.h>
#include <cinechaser/simulation/PlaybackRun.h>
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/simulation/RunVerdict.h>
#include <cinechaser/simulation/Simulator.h>

#include <optional>
#include <string>
#include <vector>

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
/// config.ini (the merged configuration), and the footage and 3D scene that the scenario's
/// [output] section asks for (writeRunFootage). The run folder is built under a temporary name and
/// renamed when complete, so it is either complete or absent. `progress` is called while
/// simulating, `render_progress` while rendering the video (both with run times).
/// [output] is read before the run starts (ConfigError).
RunOutput runScenario(const Scenario& scenario, const std::string& out_dir,
                      const ProgressCallback& progress = {},
                      const ProgressCallback& render_progress = {});

/// Writes into `dir` the video and contact sheet (writeFootage) and the 3D scene
/// (buildRunScene, when `output.scene3d`) of `run` in the world of `scenario`. Returns the
/// paths written.
std::vector<std::string> writeRunFootage(const std::string& dir, const Scenario& scenario,
                                         const RunRecord& run, const OutputOptions& output,
                                         const ProgressCallback& render_progress = {});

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
/// The footage and 3D scene of [output] are written as for runScenario.
PlaybackOutput runPlayback(const PlaybackScenario& ps, const std::string& out_dir,
                           const ProgressCallback& progress = {},
                           const ProgressCallback& render_progress = {});

/// playback.txt: the rawlog's content, what was kept and dropped, the map.
std::string playbackInfoText(const PlaybackScenario& ps);

}  // namespace cinechaser
