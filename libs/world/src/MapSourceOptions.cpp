#include <cinechaser/world/MapSourceOptions.h>

namespace cinechaser {
namespace {

using Source = MapSourceOptions::Source;
const ChoiceNames<Source> kSourceNames = {{Source::kOctoMap, "octomap"},
                                          {Source::kPoints, "points"},
                                          {Source::kSimpleMap, "simplemap"},
                                          {Source::kPrimitives, "primitives"}};

}  // namespace

const char* toString(MapSourceOptions::Source source) { return choiceName(source, kSourceNames); }

void MapSourceOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                          const std::string& s) {
  loadChoice(c, s, "source", source, kSourceNames);
  MRPT_LOAD_CONFIG_VAR(path, string, c, s);
}

void MapSourceOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                        const std::string& s) const {
  saveChoice(c, s, "source", source, kSourceNames, "octomap | points | simplemap | primitives");
  MRPT_SAVE_CONFIG_VAR_COMMENT(path, "map file, relative to this INI file's folder");
}

void MapSourceOptions::validate(const std::string& section) const {
  requireOption(!path.empty(), section, "path", "(empty)", "a map file is required");
}

}  // namespace cinechaser
