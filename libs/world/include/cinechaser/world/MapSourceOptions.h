#pragma once
#include <cinechaser/core/Options.h>

#include <string>

namespace cinechaser {

/// Where the world map comes from (INI section [world]).
struct MapSourceOptions : public StageOptions {
  enum class Source {
    kOctoMap,     ///< octomap: a .bt file
    kPoints,      ///< points: XYZ text
    kSimpleMap,   ///< simplemap: .simplemap[.gz]
    kPrimitives,  ///< primitives: an INI of boxes, cylinders, buildings
  };
  Source source = Source::kPrimitives;  ///< INI: octomap | points | simplemap | primitives
  std::string path = "";  ///< map file; a relative path is taken from the INI file's folder

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

const char* toString(MapSourceOptions::Source source);

}  // namespace cinechaser
