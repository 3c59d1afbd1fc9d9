#include <cinechaser/world/RasterOptions.h>

#include <cmath>
#include <cstdio>

namespace cinechaser {
namespace {

const ChoiceNames<RasterOptions::Region> kRegionNames = {
    {RasterOptions::Region::kContent, "content"},
    {RasterOptions::Region::kMap, "map"},
    {RasterOptions::Region::kBox, "box"}};

// "x y z" with three finite numbers, else ConfigError naming section, key and value.
mrpt::math::TPoint3D readPoint(const mrpt::config::CConfigFileBase& c, const std::string& s,
                               const std::string& key, const mrpt::math::TPoint3D& fallback) {
  const std::string text = c.read_string(s, key, "");
  if (text.find_first_not_of(" \t") == std::string::npos) return fallback;
  const auto v = parseNumberList(text, s, key);
  requireOption(v.size() == 3, s, key, text, "expected three numbers 'x y z'");
  return {v[0], v[1], v[2]};
}

std::string pointText(const mrpt::math::TPoint3D& p) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.9g %.9g %.9g", p.x, p.y, p.z);
  return buf;
}

}  // namespace

const char* toString(RasterOptions::Region region) { return choiceName(region, kRegionNames); }

void RasterOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                       const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(resolution, double, c, s);
  loadChoice(c, s, "region", region, kRegionNames);
  region_min = readPoint(c, s, "region_min", region_min);
  region_max = readPoint(c, s, "region_max", region_max);
  const std::string unknown = c.read_string(s, "unknown_is_occupied", "");
  if (unknown == "auto") {
    unknown_auto = true;
    unknown_is_occupied = false;
  } else if (!unknown.empty()) {
    unknown_auto = false;
    MRPT_LOAD_CONFIG_VAR(unknown_is_occupied, bool, c, s);
  }
  const std::string floor = c.read_string(s, "ignore_below_z", "");
  if (floor == "auto") {
    floor_auto = true;
  } else if (!floor.empty()) {
    floor_auto = false;
    MRPT_LOAD_CONFIG_VAR(ignore_below_z, double, c, s);
  }
  MRPT_LOAD_CONFIG_VAR(floor_max_thickness, double, c, s);
  MRPT_LOAD_CONFIG_VAR(content_margin, double, c, s);
  MRPT_LOAD_CONFIG_VAR(max_memory_gb, double, c, s);
}

RasterOptions RasterOptions::visibilityDefaults() {
  RasterOptions o;
  o.floor_auto = true;
  return o;
}

RasterOptions RasterOptions::collisionDefaults() {
  RasterOptions o;
  o.unknown_auto = true;
  return o;
}

RasterOptions RasterOptions::defaultsFor(const std::string& section) {
  const auto endsWith = [&](const std::string& tail) {
    return section.size() >= tail.size() &&
           section.compare(section.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (endsWith("visibility")) return visibilityDefaults();
  return endsWith("collision") ? collisionDefaults() : RasterOptions();
}

void RasterOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(resolution, "[m] voxel edge");
  saveChoice(c, s, "region", region, kRegionNames,
             "content (occupied content in the flight band, and the flight envelope) | map (the "
             "map's bounds) | box (region_min..region_max)");
  const std::string region_min_text = pointText(region_min),
                    region_max_text = pointText(region_max);
  c.write(s, "region_min", region_min_text, mrpt::config::MRPT_SAVE_NAME_PADDING(),
          mrpt::config::MRPT_SAVE_VALUE_PADDING(), "[m] x y z, lower corner when region = box");
  c.write(s, "region_max", region_max_text, mrpt::config::MRPT_SAVE_NAME_PADDING(),
          mrpt::config::MRPT_SAVE_VALUE_PADDING(), "[m] x y z, upper corner when region = box");
  if (unknown_auto) {
    c.write(s, "unknown_is_occupied", std::string("auto"), mrpt::config::MRPT_SAVE_NAME_PADDING(),
            mrpt::config::MRPT_SAVE_VALUE_PADDING(),
            "auto (unknown voxels inside the occupied content's box are occupied) | true | false");
  } else {
    MRPT_SAVE_CONFIG_VAR_COMMENT(
        unknown_is_occupied,
        "auto (unknown voxels inside the occupied content's box are occupied) | true | false");
  }
  if (floor_auto) {
    c.write(s, "ignore_below_z", std::string("auto"), mrpt::config::MRPT_SAVE_NAME_PADDING(),
            mrpt::config::MRPT_SAVE_VALUE_PADDING(),
            "auto (detect the floor per column) | [m] voxels reaching below this height become "
            "free | -inf keeps all");
  } else {
    MRPT_SAVE_CONFIG_VAR_COMMENT(ignore_below_z,
                                 "auto (detect the floor per column) | [m] voxels reaching below "
                                 "this height become free | -inf keeps all");
  }
  MRPT_SAVE_CONFIG_VAR_COMMENT(floor_max_thickness,
                               "[m] auto: thickest lowest occupied run that counts as floor");
  MRPT_SAVE_CONFIG_VAR_COMMENT(content_margin,
                               "[m] content: the altitude band grown by this cuts the content");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_memory_gb,
                               "[GB] most memory the grid and its distance field may take (13 B "
                               "per cell)");
}

void RasterOptions::validate(const std::string& section) const {
  requireOption(resolution > 0 && resolution <= 10.0, section, "resolution", resolution,
                "must be in (0, 10] m");
  if (region == Region::kBox) {
    const bool ordered =
        region_max.x > region_min.x && region_max.y > region_min.y && region_max.z > region_min.z;
    requireOption(ordered, section, "region_max", pointText(region_max),
                  "must exceed region_min = " + pointText(region_min) + " on every axis");
  }
  requireOption(std::isfinite(max_memory_gb) && max_memory_gb > 0, section, "max_memory_gb",
                max_memory_gb, "must be finite and > 0");
  if (region == Region::kBox) {
    const bool finite = std::isfinite(region_min.x) && std::isfinite(region_min.y) &&
                        std::isfinite(region_min.z) && std::isfinite(region_max.x) &&
                        std::isfinite(region_max.y) && std::isfinite(region_max.z);
    requireOption(finite, section, "region_min", pointText(region_min),
                  "region_min and region_max must be finite");
  }
  requireOption(
      !std::isnan(ignore_below_z) && ignore_below_z != std::numeric_limits<double>::infinity(),
      section, "ignore_below_z", ignore_below_z, "must be auto, a number or -inf");
  requireOption(std::isfinite(content_margin) && content_margin >= 0 && content_margin <= 100,
                section, "content_margin", content_margin, "must be in [0, 100] m");
  requireOption(floor_max_thickness > 0 && floor_max_thickness <= 10, section,
                "floor_max_thickness", floor_max_thickness, "must be in (0, 10] m");
}

}  // namespace cinechaser
