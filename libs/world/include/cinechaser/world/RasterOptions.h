#pragma once
#include <cinechaser/core/Options.h>
#include <mrpt/math/TPoint3D.h>

#include <limits>
#include <string>

namespace cinechaser {

/// How a world map is turned into a dense OccupancyGrid for one use (INI sections
/// [world.collision], [world.visibility]): the same map can be rasterised once with the
/// floor (collision) and once without it (visibility).
struct RasterOptions : public StageOptions {
  double resolution = 0.1;  ///< [m] voxel edge
  enum class Region {
    kMap,  ///< map: the map's bounds
    kBox,  ///< box: region_min..region_max (both snapped outwards to multiples of resolution)
  };
  Region region = Region::kMap;              ///< INI: map | box
  mrpt::math::TPoint3D region_min{0, 0, 0};  ///< [m] "x y z" lower corner when region = box
  mrpt::math::TPoint3D region_max{0, 0, 0};  ///< [m] "x y z" upper corner when region = box
  bool unknown_is_occupied = false;  ///< unknown voxels count as occupied (else they stay unknown,
                                     ///< which the ESDF treats as free)
  double ignore_below_z =
      -std::numeric_limits<double>::infinity();  ///< [m] voxels that reach below this height (lower
                                                 ///< face < it) are made free; -inf keeps all
  bool floor_auto = false;  ///< INI `ignore_below_z = auto`: detect the floor per column and free
                            ///< it (detectFloor); the default of [world.visibility]
  double floor_max_thickness = 0.5;  ///< [m] auto: a column's lowest occupied run counts as floor
                                     ///< when it is at most this thick

  /// The defaults of a visibility field: as the struct's, with ignore_below_z = auto.
  static RasterOptions visibilityDefaults();
  /// visibilityDefaults() for a section whose name ends in "visibility", else the defaults.
  static RasterOptions defaultsFor(const std::string& section);
  double max_memory_gb = 4.0;  ///< [GB] most memory the grid and its distance field may take
                               ///< (GridGeometry::kPeakBytesPerCell per cell)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

const char* toString(RasterOptions::Region region);

}  // namespace cinechaser
