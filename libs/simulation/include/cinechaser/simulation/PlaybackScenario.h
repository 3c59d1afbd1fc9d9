#pragma once
// A recorded sequence ready to replay: the target observations extracted from a rawlog (or
// planned through a map), the robot's path, the map and every option.
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/simulation/PlaybackOptions.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/world/LaserScanMapBuilder.h>
#include <mrpt/poses/CPose3D.h>

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace cinechaser {

/// What the playback read from the rawlog and what it kept.
struct PlaybackInputStats {
  std::size_t entries = 0;  ///< rawlog entries (observations, or action + sensory frame pairs)
  std::size_t objects = 0;  ///< serialized objects read
  std::map<std::string, std::size_t> classes;  ///< observation/action class name -> count
  std::size_t odometry_increments = 0;     ///< odometry increments integrated into the robot path
  std::string odometry_source;             ///< "actions", "observations" or "" (none used)
  std::size_t target_candidates = 0;       ///< target observations found before filtering
  std::size_t dropped_not_finite = 0;      ///< candidates with a non-finite position
  std::size_t dropped_far_from_map = 0;    ///< candidates far outside the map (nearMap)
  std::size_t dropped_out_of_order = 0;    ///< candidates not after the previous kept one
  std::size_t dropped_min_period = 0;      ///< candidates thinned out by min_period
  std::size_t dropped_after_duration = 0;  ///< candidates after the duration limit
  std::size_t dropped_no_robot_pose = 0;   ///< bearing_range: no robot pose at the stamp
  std::size_t dropped_no_landmark = 0;     ///< bearing_range: no measurement of landmark_id
  std::size_t scans_3d_inserted = 0;       ///< map source scans_3d: scans inserted into the OctoMap
  std::optional<LaserScanMapStats> laser;  ///< when the 2D-scan builder ran
  std::optional<double>
      floor_path_length;  ///< [m] target source planned: length of the planned path
  std::optional<double>
      floor_path_clearance;  ///< [m] target source planned: its min clearance in the slice
};

/// A loaded playback. `scenario` carries the world, the fields, the chase options and the
/// camera like a simulated scenario; its `target` is the observed path (observations joined
/// linearly, seconds from the first one) and its `simulation` is unused (the harness options are
/// [playback]'s).
struct PlaybackScenario {
  Scenario scenario;
  PlaybackOptions playback;
  PlaybackTargetOptions target;
  PlaybackRobotOptions robot;
  PlaybackMapOptions map;
  PredictionEvaluationOptions prediction_eval;
  ViaPointPlacementOptions via_point_placement;  ///< [via_points]
  std::string rawlog_path;                       ///< the rawlog read (resolved; empty when none)
  TimedPoints observations;  ///< target observations in time order, each fed to the pipeline at its
                             ///< own stamp
  std::vector<std::pair<Timestamp, mrpt::poses::CPose3D>>
      robot_path;  ///< robot poses (when a path was built)
  PlaybackInputStats stats;
};

/// The target observations the playback dropped as unusable, e.g. "2 target observation(s) with
/// a non-finite position or stamp, 1 more than 100 m outside the map's grid"; "" when none.
std::string droppedObservationsText(const PlaybackInputStats& stats);

/// The sections a playback file may contain (any other is an error).
const std::vector<std::string>& playbackSections();

/// True when the INI file (after [include] layering) has a [playback] section.
bool isPlaybackFile(const std::string& ini_path);

/// Applies "section.key=value" overrides (sections of playbackSections()); ConfigError otherwise.
void applyPlaybackOverrides(mrpt::config::CConfigFileMemory& cfg,
                            const std::vector<std::string>& overrides);

/// Resolves a file option: "mrpt:<path>" is the file at that path inside MRPT's shared folder
/// (mrpt::system::find_mrpt_shared_dir(), /usr/share/mrpt/ on Debian, where mrpt-common
/// installs datasets/); any other value is resolved against base_dir. Throws InputFileError
/// when the folder or the file does not exist.
std::string resolvePlaybackPath(const std::string& base_dir, const std::string& value);

/// Loads a playback INI (layered with [include]), applies overrides, reads the rawlog once
/// (RawlogReader: a truncated/corrupt rawlog or an unknown class throws InputFileError naming
/// the entry), extracts the target observations, builds or loads the map and the fields.
/// Target observations with a non-finite position, or more than kTargetMapMargin outside the
/// map's bounds, are dropped and counted (droppedObservationsText); none left: InputFileError
/// saying what was searched, what was dropped and what the rawlog holds.
PlaybackScenario loadPlaybackScenario(const std::string& ini_path,
                                      const std::vector<std::string>& overrides = {});

}  // namespace cinechaser
