#include <cinechaser/core/Options.h>
#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/simulation/Suite.h>

#include <filesystem>
#include <map>
#include <sstream>

namespace cinechaser {
namespace fs = std::filesystem;

bool isSuiteFile(const std::string& ini_path) {
  mrpt::config::CConfigFileMemory cfg;
  loadIniFileStrict(ini_path, cfg);
  return cfg.sectionExists("suite");
}

std::vector<SuiteRun> loadSuite(const std::string& suite_path) {
  mrpt::config::CConfigFileMemory cfg;
  loadIniFileStrict(suite_path, cfg);
  std::vector<std::string> sections, keys;
  cfg.getAllSections(sections);
  for (const auto& s : sections)
    if (s != "suite")
      throw ConfigError(suite_path + ": unknown section [" + s +
                        "] in a suite file (only [suite])");
  cfg.getAllKeys("suite", keys);
  for (auto k : keys) {
    while (!k.empty() && k.back() == ' ') k.pop_back();
    if (k != "scenarios" && k != "sweep" && k != "labels")
      throw ConfigError(suite_path + ": [suite] unknown key '" + k +
                        "' (known keys: scenarios, sweep, labels)");
  }
  const std::string dir = fs::path(suite_path).parent_path().string();
  std::vector<std::string> files, labels, values;
  {
    std::istringstream is(cfg.read_string("suite", "scenarios", ""));
    for (std::string f; is >> f;) files.push_back(resolvePath(dir.empty() ? "." : dir, f));
    std::istringstream il(cfg.read_string("suite", "labels", ""));
    for (std::string l; il >> l;) labels.push_back(l);
  }
  if (files.empty()) throw ConfigError(suite_path + ": [suite] scenarios is empty");
  if (!labels.empty() && labels.size() != files.size())
    throw ConfigError(suite_path + ": [suite] labels needs one label per scenario (" +
                      std::to_string(files.size()) + ")");
  const std::string sweep = cfg.read_string("suite", "sweep", "");
  std::string sweep_key;
  if (!sweep.empty()) {
    const auto eq = sweep.find('=');
    if (eq == std::string::npos)
      throw ConfigError(suite_path + ": [suite] sweep = " + sweep + ": expected section.key=v1,v2");
    sweep_key = sweep.substr(0, eq);
    std::string v = sweep.substr(eq + 1);
    std::stringstream ss(v);
    for (std::string item; std::getline(ss, item, ',');) {
      while (!item.empty() && item.front() == ' ') item.erase(item.begin());
      while (!item.empty() && item.back() == ' ') item.pop_back();
      if (!item.empty()) values.push_back(item);
    }
    if (values.empty()) throw ConfigError(suite_path + ": [suite] sweep has no values");
  }
  std::vector<SuiteRun> runs;
  const auto requireName = [&](const std::string& run, const std::string& from) {
    const std::string problem = runNameProblem(run);
    if (!problem.empty())
      throw ConfigError(suite_path + ": [suite] " + from + ": run name '" + run + "' " + problem);
  };
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string label = labels.empty() ? fs::path(files[i]).stem().string() : labels[i];
    requireName(label, labels.empty() ? "scenarios (the file's stem)" : "labels = " + labels[i]);
    if (values.empty()) {
      runs.push_back({label, files[i], {}, {}});
      continue;
    }
    const std::string short_key = sweep_key.substr(sweep_key.find_last_of('.') + 1);
    for (const auto& v : values) {
      requireName(label + "_" + short_key + v, "sweep = " + sweep);
      runs.push_back(
          {label + "_" + short_key + v, files[i], {sweep_key + "=" + v}, {{short_key, v}}});
    }
  }
  return runs;
}

std::vector<SuiteRun> expandRunInputs(const std::vector<std::string>& ini_files) {
  std::vector<SuiteRun> runs;
  for (const auto& f : ini_files) {
    if (isSuiteFile(f)) {
      for (auto& r : loadSuite(f)) runs.push_back(std::move(r));
    } else {
      runs.push_back({"", f, {}, {}});
    }
  }
  return runs;
}

}  // namespace cinechaser
