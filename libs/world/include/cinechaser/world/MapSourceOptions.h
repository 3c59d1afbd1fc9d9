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
  /// Whether a points or simplemap source becomes walls (a 2D map) or stays as read (3D).
  enum class Extrude {
    kAuto,    ///< auto: extruded when its points lie within kFlatMapThickness in z
    kAlways,  ///< true: always extruded
    kNever,   ///< false: never (the points are 3D)
  };
  Source source = Source::kPrimitives;  ///< INI: octomap | points | simplemap | primitives |
                                        ///< gridmap
  std::string path = "";          ///< map file; a relative path is taken from the INI file's folder
  double image_resolution = 0.0;  ///< [m] gridmap from an image (not .gridmap[.gz]): one pixel's
                                  ///< size (required for an image)
  double wall_height = 2.5;       ///< [m] gridmap, extruded points: walls this tall
  double ground_z = 0.0;          ///< [m] gridmap, extruded points: height of the walls' base
  Extrude extrude = Extrude::kAuto;  ///< INI: auto | true | false (points and simplemap only)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// [m] a points or simplemap source whose points span at most this in z is a 2D map (laser scans
/// at the scanner's height, or x y points): with extrude = auto it is extruded into walls.
inline constexpr double kFlatMapThickness = 0.05;

const char* toString(MapSourceOptions::Source source);

}  // namespace cinechaser
