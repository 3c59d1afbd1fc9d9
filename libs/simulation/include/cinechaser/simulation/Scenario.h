#pragma once
#include <cinechaser/pipeline/ChasePipeline.h>
#include <cinechaser/pipeline/NavigatorOptions.h>
#include <cinechaser/simulation/SimulationOptions.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/MappingOptions.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/config/CConfigFileMemory.h>
#include <mrpt/math/TBoundingBox.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace cinechaser {

class WorldMap;
struct FlightEnvelope;

/// A fully loaded chase scenario: world, fields, target motion and every option.
/// INI sections: [scenario] (name), [world] (+ [world.collision], [world.visibility]),
/// [target], [camera], [simulation], [mapping], [pipeline], [prediction], [preplanner],
/// [smoother], [navigator], and [output] (read by the report library). Any other section is an
/// error (a typo must not be ignored).
struct Scenario {
  std::string name;      ///< [scenario] name (default: the file's stem)
  std::string ini_path;  ///< the file it was loaded from
  std::string world_description;
  mrpt::math::TBoundingBox map_bounds;     ///< [m] the map's bounds (outside: not in the map)
  std::vector<std::string> warnings;       ///< found before the run (checkBeforeRun, the map)
  OccupancyGrid collision_grid;            ///< rasterised with [world.collision]
  OccupancyGrid visibility_grid;           ///< rasterised with [world.visibility]
  std::shared_ptr<const Esdf> collision;   ///< phi for clearance (floor kept)
  std::shared_ptr<const Esdf> visibility;  ///< phi for psi (floor removed)
  PiecewiseLinearTrajectory target;        ///< true target motion, seconds from t = 0
  std::vector<mrpt::math::TPoint3D> via_points;
  TargetOptions target_options;
  ChaseOptions chase;
  NavigatorOptions navigator;  ///< [navigator]
  SimulationOptions simulation;
  MappingOptions mapping;  ///< [mapping]: known map, or built online from the drone's scans
  /// mode = online: [mapping] prior rasterised on the collision grid's geometry (kUnknown where
  /// it says nothing); null without a prior.
  std::shared_ptr<const OccupancyGrid> mapping_prior;
  mrpt::config::CConfigFileMemory config;  ///< the merged configuration (after overrides)
};

/// The sections a scenario file may contain.
const std::vector<std::string>& scenarioSections();

/// Applies "section.key=value" overrides (the section may contain dots; the key may not).
/// Throws ConfigError for a malformed override or an unknown section.
void applyOverrides(mrpt::config::CConfigFileMemory& cfg,
                    const std::vector<std::string>& overrides);
/// The same with another list of known sections (e.g. playbackSections()).
void applyOverrides(mrpt::config::CConfigFileMemory& cfg, const std::vector<std::string>& overrides,
                    const std::vector<std::string>& known_sections);

/// Resolves the file named by `[section] key` (if set) against the folder of the INI file that set
/// it (`source_dirs`, from loadLayeredIni; else `default_dir`), writes the absolute path back
/// into `cfg` and returns it (empty when unset). `resolve` maps (folder, value) to a path.
std::string resolveFileOption(
    mrpt::config::CConfigFileMemory& cfg, const std::map<std::string, std::string>& source_dirs,
    const std::string& section, const std::string& key, const std::string& default_dir,
    const std::function<std::string(const std::string&, const std::string&)>& resolve =
        resolvePath);

/// The sections every run shares: [pipeline], [prediction], [preplanner], [smoother] into
/// `chase` (with [camera]) and [navigator] (strict: ConfigError).
void loadChaseSections(const mrpt::config::CConfigFileBase& cfg, Scenario& scenario);

/// The space a run flies in: the box of `path` (the target's positions) and of the chaser's start
/// when `harness` gives it as a point, grown in x and y by the chaser's reach (the preplanner's
/// d_u or the start distance, whichever is larger, plus kEnvelopeSlack); in z from the lowest of
/// those points and the preplanner's min_altitude to the highest viewpoint (the path's top +
/// target_height + d_u, at most max_altitude, and at least the chaser's start).
FlightEnvelope flightEnvelope(const std::vector<mrpt::math::TPoint3D>& path,
                              const ChaseOptions& chase, const HarnessOptions& harness);
/// [m] added to the chaser's reach in flightEnvelope (the smoothed path may leave its viewpoints).
inline constexpr double kEnvelopeSlack = 1.0;

/// A map whose content is thinner in z than this share of the flight band gets a warning.
inline constexpr double kThinMapShare = 0.5;

/// Rasterises `world` with [world.collision] and [world.visibility] into the scenario's grids;
/// region = content (the default) uses `envelope` (see WorldMap::gridGeometry). With an
/// envelope, a map thinner in z than kThinMapShare of its altitude band adds a warning.
void rasterizeWorld(const WorldMap& world, const mrpt::config::CConfigFileBase& cfg,
                    Scenario& scenario, const FlightEnvelope* envelope = nullptr);

/// Computes the scenario's two fields from its grids (one field when `shared_field`: the
/// visibility field is then the collision field).
void computeFields(Scenario& scenario, bool shared_field = false);

/// [m] how far outside the map's box a target point or a via-point may lie: beyond
/// it (a typo, 1e200 in a file) every line-of-sight and distance query is meaningless.
constexpr double kTargetMapMargin = 100.0;

/// True when `p` is finite and within the box `b` grown by kTargetMapMargin on every side.
bool nearMap(const mrpt::math::TPoint3D& p, const mrpt::math::TBoundingBox& b);
/// nearMap over the box of the grid `g`.
bool nearMap(const mrpt::math::TPoint3D& p, const GridGeometry& g);

/// Loads a scenario INI (layered with [include]), applies overrides and builds the fields.
/// Throws ConfigError / MapLoadError / std::runtime_error with the file and what is wrong.
Scenario loadScenario(const std::string& ini_path, const std::vector<std::string>& overrides = {});

/// Same, from an already merged configuration; relative paths are taken from base_dir.
Scenario loadScenario(const mrpt::config::CConfigFileMemory& cfg, const std::string& base_dir,
                      const std::string& default_name);

}  // namespace cinechaser
