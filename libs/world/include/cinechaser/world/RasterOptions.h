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
  double resolution = 0.1;     ///< [m] voxel edge
  std::string region = "map";  ///< map: the map's bounds; box: region_min..region_max (both snapped
                               ///< outwards to multiples of resolution)
  mrpt::math::TPoint3D region_min{0, 0, 0};  ///< [m] "x y z" lower corner when region = box
  mrpt::math::TPoint3D region_max{0, 0, 0};  ///< [m] "x y z" upper corner when region = box
  bool unknown_is_occupied = false;  ///< unknown voxels count as occupied (else they stay unknown,
                                     ///< which the ESDF treats as free)
  double ignore_below_z =
      -std::numeric_limits<double>::infinity();  ///< [m] voxels whose centre lies below this height
                                                 ///< are made free (removes a floor); -inf keeps
                                                 ///< all
  double max_memory_gb = 4.0;  ///< [GB] most memory the grid and its distance field may take
                               ///< (GridGeometry::kPeakBytesPerCell per cell)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

}  // namespace cinechaser
