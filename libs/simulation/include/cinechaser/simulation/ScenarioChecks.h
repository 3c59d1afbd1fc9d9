#pragma once
// Checks of a loaded scenario before its run: does the target's path agree with the map, and is
// the chaser's start free? Each finding names its likely cause and the key to change.
#include <cinechaser/simulation/ChaseHarness.h>

#include <string>
#include <vector>

namespace cinechaser {

/// The keys a check's message tells the user to change, which differ between the simulator and
/// playback.
struct CheckKeys {
  std::string run_section = "simulation";  ///< the section holding chaser_start, start_distance
  std::string target_keys = "[target] file, z_offset";  ///< where the target's positions are set
  std::string frame_keys =
      "[target] file (positions in the map's frame), z_offset";  ///< what fixes a frame mismatch
};

/// The thresholds of checkBeforeRun, as shares of the target path's duration.
struct CheckRules {
  double warn_share = 0.05;  ///< warning when more than this share of the path lies inside
                             ///< obstacles, outside the map, or below the floor
  double error_share = 0.5;  ///< error when more than this share lies below the floor, or in
                             ///< occupied, unknown or outside space (frames disagree)
  double sample_dt = 0.1;    ///< [s] the path is sampled at this spacing
};

/// Where the target's path lies, as shares of its duration (the position lifted by one voxel of
/// the collision grid, so that a target standing on the floor is in free space).
struct TargetPathReport {
  std::size_t samples = 0;
  double occupied = 0;     ///< in an occupied voxel
  double unknown = 0;      ///< in an unknown voxel (or outside the grid) inside the map's x, y
  double outside = 0;      ///< outside the map's bounds in x and y
  double below_floor = 0;  ///< more than one voxel below the top of the floor in its column
  double off_heights = 0;  ///< inside the map's x, y but above or below its heights (not counted
                           ///< as occupied, unknown or outside)
  double first_occupied_t = -1, first_outside_t = -1,
         first_below_t = -1;           ///< [s] first time of each (-1: never)
  double floor_top_z = 0;              ///< [m] floor top under the first sample below it
  mrpt::math::TPoint3D first_below{};  ///< [m] that sample's position
};

/// Classifies the scenario's target path against its collision grid and map bounds.
TargetPathReport classifyTargetPath(const Scenario& scenario, const CheckRules& rules = {});

/// Checks before a run. Throws ConfigError, naming the likely cause and the key to change, when
/// the run cannot mean anything: the chaser's start is inside an obstacle; the target is below the
/// floor, or in occupied, unknown or outside space (its frame disagrees with the map's), for more
/// than error_share of its path. Returns warnings (one sentence each, with the key) when more than
/// warn_share of the path lies inside obstacles, outside the map or below the floor.
std::vector<std::string> checkBeforeRun(const Scenario& scenario, const HarnessOptions& harness,
                                        const CheckKeys& keys, const CheckRules& rules = {});

}  // namespace cinechaser
