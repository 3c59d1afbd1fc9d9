#pragma once
// A suite: several scenario (or playback) files, optionally swept over one option, run one
// after the other and summarised in one table.
#include <string>
#include <utility>
#include <vector>

namespace cinechaser {

/// One run of a suite: a scenario file, its overrides and the parameters shown in the table.
struct SuiteRun {
  std::string label;                                            ///< column header, e.g. "A_w_v5"
  std::string ini_path;                                         ///< scenario INI
  std::vector<std::string> overrides;                           ///< "section.key=value"
  std::vector<std::pair<std::string, std::string>> parameters;  ///< e.g. {"w_v", "5"}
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

}  // namespace cinechaser
