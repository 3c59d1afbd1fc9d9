#pragma once
#include <cinechaser/pipeline/RunRecord.h>
#include <cinechaser/simulation/Simulator.h>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace cinechaser {

/// One run of a suite: a scenario file, its overrides and the parameters shown in the table.
struct SuiteRun {
  std::string label;                                             ///< column header, e.g. "A w_v=5"
  std::string ini_path;                                          ///< scenario INI
  std::vector<std::string> overrides;                            ///< "section.key=value"
  std::vector<std::pair<std::string, std::string>> parameters;   ///< e.g. {"w_v", "5"}
};

/// True when the INI file has a [suite] section.
bool isSuiteFile(const std::string& ini_path);

/// Expands a suite file: [suite] scenarios = a.ini b.ini (relative to the suite file),
/// optional sweep = section.key=v1,v2 (each scenario runs once per value), optional
/// labels = A B (one per scenario; default: scenario file stems). Unknown keys: ConfigError.
std::vector<SuiteRun> loadSuite(const std::string& suite_path);

/// Expands a command line's INI files into runs: a suite file gives its runs, any other file
/// one run with no label (the scenario's own name is used).
std::vector<SuiteRun> expandRunInputs(const std::vector<std::string>& ini_files);

/// What runScenario produced.
struct RunOutput {
  std::string name;
  std::string directory;  ///< where its files are
  RunRecord record;
  RunMetrics metrics;
};

/// Builds the folder `<out_dir>/<name>/` all or nothing: `write` fills `<out_dir>/<name>.tmp-<pid>/`
/// (its argument), which then replaces any previous `<name>/`. If `write` throws, the temporary
/// folder is removed and the exception passes on. Returns the final folder.
std::string writeFolderAtomically(const std::string& out_dir, const std::string& name,
                                  const std::function<void(const std::string& dir)>& write);

/// Simulates `scenario` and writes into `<out_dir>/<name>/`: metrics.json, metrics.md,
/// metrics.csv, samples.csv, replans.csv, run.rawlog, topdown.png, timeplots.png,
/// config.ini (the merged configuration). The run folder is built under a temporary name and
/// renamed when complete, so it is either complete or absent.
RunOutput runScenario(const Scenario& scenario, const std::string& out_dir, const ProgressCallback& progress = {});

}  // namespace cinechaser
