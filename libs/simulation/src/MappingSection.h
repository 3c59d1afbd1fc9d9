#pragma once
// The [mapping] section of a scenario or a playback file.
#include <cinechaser/simulation/Scenario.h>
#include <mrpt/config/CConfigFileBase.h>

#include <string>

namespace cinechaser {

/// Loads [mapping] into `sc.mapping` (strict keys). With mode = online, requires the collision
/// and visibility grids to be one grid (ConfigError otherwise) and rasterises [mapping] prior
/// (a `.bt` or primitives `.ini`, relative to `base_dir`) on it into `sc.mapping_prior`. Call it
/// after the grids are built.
void loadMappingSection(const mrpt::config::CConfigFileBase& cfg, const std::string& base_dir,
                        Scenario& sc);

/// The online map's grid for a true grid `truth`: `truth` itself when its corner is a multiple
/// of its resolution (the rasterised worlds), else the grid of the same resolution whose corner
/// is the multiple just below, one cell longer per axis (it covers `truth`; a map built from 2D
/// laser scans starts at the scans' bounds). OctoMap's voxels are aligned with such a grid.
GridGeometry onlineMapGeometry(const GridGeometry& truth);

}  // namespace cinechaser
