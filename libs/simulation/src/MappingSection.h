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

}  // namespace cinechaser
