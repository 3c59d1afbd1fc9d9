#include <cinechaser/world/MapSourceOptions.h>

#include <cmath>

namespace cinechaser {
namespace {

using Source = MapSourceOptions::Source;
const ChoiceNames<Source> kSourceNames = {{Source::kOctoMap, "octomap"},
                                          {Source::kPoints, "points"},
                                          {Source::kSimpleMap, "simplemap"},
                                          {Source::kPrimitives, "primitives"},
                                          {Source::kGridMap, "gridmap"}};
using Extrude = MapSourceOptions::Extrude;
const ChoiceNames<Extrude> kExtrudeNames = {
    {Extrude::kAuto, "auto"}, {Extrude::kAlways, "true"}, {Extrude::kNever, "false"}};

}  // namespace

const char* toString(MapSourceOptions::Source source) { return choiceName(source, kSourceNames); }

void MapSourceOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                          const std::string& s) {
  loadChoice(c, s, "source", source, kSourceNames);
  MRPT_LOAD_CONFIG_VAR(path, string, c, s);
  MRPT_LOAD_CONFIG_VAR(image_resolution, double, c, s);
  MRPT_LOAD_CONFIG_VAR(wall_height, double, c, s);
  MRPT_LOAD_CONFIG_VAR(ground_z, double, c, s);
  loadChoice(c, s, "extrude", extrude, kExtrudeNames);
}

void MapSourceOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                        const std::string& s) const {
  saveChoice(c, s, "source", source, kSourceNames,
             "octomap | points | simplemap | primitives | gridmap");
  MRPT_SAVE_CONFIG_VAR_COMMENT(path, "map file, relative to this INI file's folder");
  MRPT_SAVE_CONFIG_VAR_COMMENT(image_resolution,
                               "[m] gridmap from an image: one pixel's size (required)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(
      wall_height, "[m] gridmap, extruded points: occupied cells become walls this tall");
  MRPT_SAVE_CONFIG_VAR_COMMENT(ground_z, "[m] gridmap, extruded points: height of the walls' base");
  saveChoice(c, s, "extrude", extrude, kExtrudeNames,
             "points, simplemap: auto (extruded into walls when the points are flat, a 2D map) | "
             "true | false");
}

void MapSourceOptions::validate(const std::string& section) const {
  requireOption(!path.empty(), section, "path", "(empty)", "a map file is required");
  requireOption(std::isfinite(wall_height) && wall_height > 0 && wall_height <= 1000, section,
                "wall_height", wall_height, "must be in (0, 1000] m");
  requireOption(std::isfinite(ground_z) && std::fabs(ground_z) <= 1e4, section, "ground_z",
                ground_z, "must be finite, at most 1e4 m in magnitude");
  requireOption(std::isfinite(image_resolution) && image_resolution >= 0 && image_resolution <= 100,
                section, "image_resolution", image_resolution, "must be in [0, 100] m");
  requireOption(
      extrude != Extrude::kAlways || source == Source::kPoints || source == Source::kSimpleMap,
      section, "extrude", "true",
      std::string("is for source = points or simplemap only (source = ") + toString(source) + ")");
}

}  // namespace cinechaser
