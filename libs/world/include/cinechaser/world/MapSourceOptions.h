#pragma once
#include <cinechaser/core/Options.h>

#include <string>

namespace cinechaser {

/// Where the world map comes from (INI section [world]).
struct MapSourceOptions : public StageOptions {
  std::string source = "primitives";  ///< octomap (.bt), points (XYZ .txt), simplemap
                                      ///< (.simplemap[.gz]) or primitives (.ini)
  std::string path = "";  ///< map file; a relative path is taken from the INI file's folder

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

}  // namespace cinechaser
