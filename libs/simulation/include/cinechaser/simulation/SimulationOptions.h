#pragma once
#include <cinechaser/core/Options.h>
#include <cinechaser/pipeline/SimulatedVehicle.h>
#include <cinechaser/simulation/ChaseHarness.h>

#include <string>

namespace cinechaser {

/// Options of the closed-loop simulator, INI section [simulation].
struct SimulationOptions : public StageOptions {
  HarnessOptions
      harness;  ///< dt, plan_sample_dt, chaser_start, start_distance, start_elevation, progress
  double duration = 0.0;  ///< [s] simulated time; 0: until the target path ends plus `tail`
  double tail = 2.0;      ///< [s] extra time after the target path ends (duration = 0)
  double observation_rate = 10.0;  ///< [Hz] target observations per second
  double noise_std = 0.0;          ///< [m] std. dev. of Gaussian noise on each observed coordinate
  double dropout_probability = 0.0;  ///< [-] probability that an observation is lost
  int seed = 1;                      ///< [-] seed of the noise and dropout generator
  TrackingModel chaser_model = TrackingModel::kExact;  ///< exact: the drone follows its reference
                                                       ///< exactly; second_order: PD tracking
  double tracking_frequency =
      3.0;                        ///< [rad/s] natural frequency of the second-order tracking model
  double tracking_damping = 0.9;  ///< [-] damping ratio of the second-order tracking model

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// Where the target's motion comes from, INI section [target].
struct TargetOptions : public StageOptions {
  enum class Type {
    kScripted,      ///< scripted: a polyline through waypoints at a speed profile
    kCsv,           ///< csv: t,x,y,z rows
    kInterpolator,  ///< interpolator: CPose3DInterpolator text
    kRawlog,        ///< rawlog: CObservationRobotPose
    kMrptNav,  ///< mrpt_nav: MRPT's reactive navigator through the waypoints ([target.mrpt_nav])
  };
  Type type = Type::kScripted;  ///< where the motion comes from (INI: scripted | csv | interpolator
                                ///< | rawlog | mrpt_nav)
  std::string waypoints = "";   ///< scripted: "x y z; x y z; ..." [m]
  std::string via_points = "auto";  ///< via-points G known to the drone: auto (scripted,
                                    ///< mrpt_nav: the waypoints after the first; file targets:
                                    ///< placed along the path by [via_points] spacing, turn, as
                                    ///< playback places them) | none | "x y z; ..." [m]
  double speed = 0.5;               ///< [m/s] scripted: nominal speed
  std::string speed_factors = "";   ///< scripted: per-segment speed multipliers (empty: 1)
  std::string pauses = "";          ///< [s] scripted: wait at each waypoint (empty: none)
  std::string file =
      "";  ///< csv/interpolator/rawlog: the trajectory file (relative to the INI's folder)
  std::string sensor_label =
      "target";           ///< rawlog: sensor label of the target's CObservationRobotPose
  double z_offset = 0.0;  ///< [m] csv/interpolator/rawlog: added to the z of every position (e.g.
                          ///< a path recorded at z = 0 on a floor whose top is higher)

  /// True for the types whose motion comes from a file (csv, interpolator, rawlog).
  bool fromFile() const;

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

const char* toString(TrackingModel model);
const char* toString(TargetOptions::Type type);

}  // namespace cinechaser
