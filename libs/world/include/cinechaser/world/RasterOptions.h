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
    kContent,  ///< content: the occupied content within the flight envelope's altitude band
               ///< (grown by content_margin), joined with the envelope (WorldMap::gridGeometry)
    kMap,      ///< map: the map's bounds
    kBox,      ///< box: region_min..region_max (both snapped outwards to multiples of resolution)
  };
  Region region = Region::kContent;          ///< INI: content | map | box
  mrpt::math::TPoint3D region_min{0, 0, 0};  ///< [m] "x y z" lower corner when region = box
  mrpt::math::TPoint3D region_max{0, 0, 0};  ///< [m] "x y z" upper corner when region = box
  bool unknown_is_occupied = false;  ///< unknown voxels count as occupied (else they stay unknown,
                                     ///< which the ESDF treats as free)
  bool unknown_auto = false;  ///< INI `unknown_is_occupied = auto`: unknown voxels inside the box
                              ///< of the map's occupied content count as occupied, those outside
                              ///< stay unknown; the default of [world.collision]
  double ignore_below_z =
      -std::numeric_limits<double>::infinity();  ///< [m] voxels that reach below this height (lower
                                                 ///< face < it) are made free; -inf keeps all
  bool floor_auto = false;  ///< INI `ignore_below_z = auto`: detect the floor per column and free
                            ///< it (detectFloor); the default of [world.visibility]
  double floor_max_thickness = 0.5;  ///< [m] auto: a column's lowest occupied run counts as floor
                                     ///< when it is at most this thick

  /// The defaults of a visibility field: as the struct's, with ignore_below_z = auto.
  static RasterOptions visibilityDefaults();
  /// The defaults of a collision field: as the struct's, with unknown_is_occupied = auto.
  static RasterOptions collisionDefaults();
  /// visibilityDefaults() for a section whose name ends in "visibility", collisionDefaults() for
  /// one ending in "collision", else the defaults.
  static RasterOptions defaultsFor(const std::string& section);
  double content_margin = 2.0;  ///< [m] content: the altitude band is grown by this before the
                                ///< content is cut to it (obstacles nearer than this to the band
                                ///< stay in the field)
  double max_memory_gb = 4.0;   ///< [GB] most memory the grid and its distance field may take
                                ///< (GridGeometry::kPeakBytesPerCell per cell)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

const char* toString(RasterOptions::Region region);

}  // namespace cinechaser
