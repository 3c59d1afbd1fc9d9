#pragma once
#include <cinechaser/pipeline/RunRecord.h>
#include <cinechaser/simulation/Simulator.h>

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

/// What runScenario produced.
struct RunOutput {
  std::string name;
  std::string directory;  ///< where its files are
  RunRecord record;
  RunMetrics metrics;
};

/// Simulates `scenario` and writes into `<out_dir>/<name>/`: metrics.json, metrics.md,
/// metrics.csv, samples.csv, replans.csv, run.rawlog, topdown.png, timeplots.png,
/// config.ini (the merged configuration). The run folder is built under a temporary name and
/// renamed when complete, so it is either complete or absent.
RunOutput runScenario(const Scenario& scenario, const std::string& out_dir, const ProgressCallback& progress = {});

}  // namespace cinechaser
