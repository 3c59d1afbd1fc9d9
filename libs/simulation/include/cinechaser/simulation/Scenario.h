#pragma once
#include <cinechaser/pipeline/ChasePipeline.h>
#include <cinechaser/simulation/CameraModel.h>
#include <cinechaser/simulation/SimulationOptions.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <memory>
#include <string>
#include <vector>

namespace cinechaser {

/// A fully loaded chase scenario: world, fields, target motion and every option.
/// INI sections: [scenario] (name), [world] (+ [world.collision], [world.visibility]),
/// [target], [camera], [simulation], [pipeline], [prediction], [preplanner], [smoother].
/// Any other section is an error (a typo must not be ignored).
struct Scenario {
  std::string name;                          ///< [scenario] name (default: the file's stem)
  std::string ini_path;                      ///< the file it was loaded from
  std::string world_description;
  OccupancyGrid collision_grid;              ///< rasterised with [world.collision]
  OccupancyGrid visibility_grid;             ///< rasterised with [world.visibility]
  std::shared_ptr<const Esdf> collision;     ///< phi for clearance (floor kept)
  std::shared_ptr<const Esdf> visibility;    ///< phi for psi (floor removed)
  PiecewiseLinearTrajectory target;          ///< true target motion, seconds from t = 0
  std::vector<mrpt::math::TPoint3D> via_points;
  TargetOptions target_options;
  ChaseOptions chase;
  SimulationOptions simulation;
  CameraOptions camera;
  mrpt::config::CConfigFileMemory config;    ///< the merged configuration (after overrides)
};

/// The sections a scenario file may contain.
const std::vector<std::string>& scenarioSections();

/// Applies "section.key=value" overrides (the section may contain dots; the key may not).
/// Throws ConfigError for a malformed override or an unknown section.
void applyOverrides(mrpt::config::CConfigFileMemory& cfg, const std::vector<std::string>& overrides);
/// The same with another list of known sections (e.g. playbackSections()).
void applyOverrides(mrpt::config::CConfigFileMemory& cfg, const std::vector<std::string>& overrides,
                    const std::vector<std::string>& known_sections);

/// Loads a scenario INI (layered with [include]), applies overrides and builds the fields.
/// Throws ConfigError / MapLoadError / std::runtime_error with the file and what is wrong.
Scenario loadScenario(const std::string& ini_path, const std::vector<std::string>& overrides = {});

/// Same, from an already merged configuration; relative paths are taken from base_dir.
Scenario loadScenario(const mrpt::config::CConfigFileMemory& cfg, const std::string& base_dir,
                      const std::string& default_name);

}  // namespace cinechaser
