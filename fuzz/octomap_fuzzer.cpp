// Fuzz target: the OctoMap .bt loader, then the path a user's map takes: the grid (under a
// memory budget) and its distance field.
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/WorldMap.h>

#include "FuzzTargets.h"

namespace cinechaser::fuzz {

int octomapLoader(const std::uint8_t* data, std::size_t size) {
  const std::string path = writeScratch("map.bt", data, size);
  try {
    const WorldMap map = WorldMap::loadOctoMap(path);
    const auto b = map.bounds();
    if (!(map.nativeResolution() > 0) || b.min.x > b.max.x || b.min.y > b.max.y ||
        b.min.z > b.max.z)
      throw std::logic_error("octomap: loaded with a bad resolution or bounds: " +
                             map.description());
    RasterOptions options;
    options.max_memory_gb = 0.05;  // the product's check, at a fuzzing budget
    try {
      const OccupancyGrid grid = map.rasterize(options);
      const Esdf field = Esdf::compute(grid);
      if (field.empty()) throw std::logic_error("octomap: empty distance field");
    } catch (const std::invalid_argument& e) {  // over the budget: rasterize's documented error
      noteRejected("octomap", e);
    }
  } catch (const MapLoadError& e) {
    noteRejected("octomap", e);
  }
  return 0;
}

}  // namespace cinechaser::fuzz

CINECHASER_FUZZ_ENTRY(octomapLoader)
