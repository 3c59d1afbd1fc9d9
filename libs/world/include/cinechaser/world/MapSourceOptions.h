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
    kGridMap,     ///< gridmap: a 2D mrpt::maps::COccupancyGridMap2D (.gridmap[.gz]) or an image
  };
  Source source = Source::kPrimitives;  ///< INI: octomap | points | simplemap | primitives |
                                        ///< gridmap
  std::string path = "";          ///< map file; a relative path is taken from the INI file's folder
  double image_resolution = 0.0;  ///< [m] gridmap from an image (not .gridmap[.gz]): one pixel's
                                  ///< size (required for an image)
  double wall_height = 2.5;       ///< [m] gridmap: occupied cells become walls this tall
  double ground_z = 0.0;          ///< [m] gridmap: height of the walls' base

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

const char* toString(MapSourceOptions::Source source);

}  // namespace cinechaser
