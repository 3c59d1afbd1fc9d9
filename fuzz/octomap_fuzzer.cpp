// Fuzz target: the OctoMap .bt loader.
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
  } catch (const MapLoadError& e) {
    noteRejected("octomap", e);
  }
  return 0;
}

}  // namespace cinechaser::fuzz

CINECHASER_FUZZ_ENTRY(octomapLoader)
