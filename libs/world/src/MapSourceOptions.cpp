#include <cinechaser/world/MapSourceOptions.h>

#include <set>

namespace cinechaser {

void MapSourceOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                          const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(source, string, c, s);
  MRPT_LOAD_CONFIG_VAR(path, string, c, s);
}

void MapSourceOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                        const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(source, "octomap | points | simplemap | primitives");
  MRPT_SAVE_CONFIG_VAR_COMMENT(path, "map file, relative to this INI file's folder");
}

void MapSourceOptions::validate(const std::string& section) const {
  static const std::set<std::string> kSources = {"octomap", "points", "simplemap", "primitives"};
  requireOption(kSources.count(source) > 0, section, "source", source,
                "must be one of octomap, points, simplemap, primitives");
  requireOption(!path.empty(), section, "path", "(empty)", "a map file is required");
}

}  // namespace cinechaser
