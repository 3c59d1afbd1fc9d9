#pragma once
#include <cinechaser/core/Options.h>
#include <cinechaser/core/PiecewiseLinearTrajectory.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/config/CConfigFileBase.h>
#include <mrpt/math/TPose2D.h>
#include <mrpt/system/COutputLogger.h>

#include <string>
#include <vector>

namespace cinechaser {

/// Our options of the MRPT-navigated ground target, INI section [target.mrpt_nav]. The
/// navigator itself is configured by MRPT's own sections (see reactiveNavigationSections()).
struct ReactiveTargetOptions : public StageOptions {
  double dt = 0.1;         ///< [s] simulation step of the robot = period of navigationStep()
  double timeout = 600.0;  ///< [s] simulated time allowed to reach the last waypoint
  double waypoint_radius =
      0.4;  ///< [m] a waypoint is reached within this distance (TWaypoint::allowed_distance)
  double sense_range =
      10.0;  ///< [m] obstacle points farther than this from the robot are not sensed
  double waypoint_speed_ratio =
      0.0;  ///< [-] speed at each waypoint / max speed (TWaypoint::speed_ratio; 0: stop there)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// A differential-drive ground robot's route: it starts at `start` heading to the first
/// waypoint and navigates through `waypoints` in order; it moves on the plane z = start.z.
struct ReactiveTargetInput {
  const OccupancyGrid* grid =
      nullptr;  ///< obstacles: the occupied cells of the slice at z = start.z
  mrpt::math::TPoint3D start{0, 0, 0};
  std::vector<mrpt::math::TPoint3D> waypoints;
};

/// What the MRPT navigator did.
struct ReactiveTargetResult {
  enum class Status {
    kCompleted,        ///< every waypoint reached
    kTimeout,          ///< not done within `timeout`
    kNavigationError,  ///< MRPT's navigator reported an error (blocked, no way)
  };
  Status status = Status::kCompleted;
  std::string message;
  PiecewiseLinearTrajectory trajectory;    ///< true target motion, seconds from 0, z = start.z
  std::vector<mrpt::math::TPose2D> poses;  ///< the robot's pose at each trajectory knot
  std::vector<double> waypoint_times;      ///< [s] when each waypoint was reached (NaN: never)
  std::vector<mrpt::math::TPoint2D>
      obstacle_points;    ///< the slice's obstacle points the robot sensed from
  double compute_ms = 0;  ///< [ms] wall time of the whole simulation
};

const char* toString(ReactiveTargetResult::Status s);

/// MRPT's INI sections read by CReactiveNavigationSystem and its parts (holonomic methods,
/// motion decider, obstacle filter). A scenario may contain them.
const std::vector<std::string>& reactiveNavigationSections();

/// Simulates `mrpt::kinematics::CVehicleSimul_DiffDriven` driven by
/// `mrpt::nav::CReactiveNavigationSystem` through the waypoints (CWaypointsNavigator,
/// no skipping), offline: the robot senses the boundary cells of the grid's slice at its
/// height within `sense_range` (robot-centric CSimplePointsMap). `mrpt_config` holds MRPT's
/// sections (PTGs, holonomic method, robot shape). Missing/invalid MRPT sections: ConfigError.
/// An empty grid or no waypoints: std::invalid_argument. MRPT's log goes to `logger`.
ReactiveTargetResult simulateReactiveTarget(const ReactiveTargetInput& input,
                                            const ReactiveTargetOptions& options,
                                            const mrpt::config::CConfigFileBase& mrpt_config,
                                            mrpt::system::COutputLogger* logger = nullptr);

}  // namespace cinechaser
