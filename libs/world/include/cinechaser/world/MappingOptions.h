#pragma once
#include <cinechaser/core/Options.h>

#include <cmath>
#include <string>

namespace cinechaser {

/// Chase while mapping: the drone's depth sensor and its online map, INI section [mapping]
/// (doc/mapping.md).
struct MappingOptions : public StageOptions {
  enum class Mode {
    kKnown,   ///< known: the planner knows the whole map before the flight (the paper)
    kOnline,  ///< online: the planner's map is built from the drone's own depth scans
  };
  enum class Look {
    kCamera,    ///< camera: the sensor looks where the camera looks (yaw and pitch)
    kTravel,    ///< travel: along the drone's horizontal velocity while faster than
                ///< kLookTravelMinSpeed, else where the camera looks (the exploration bias)
    kForecast,  ///< forecast: every other scan as travel, the others towards the target's
                ///< forecast at the end of its horizon (the space the target is heading into)
  };
  Mode mode = Mode::kKnown;         ///< INI: known | online
  double range = 8.0;               ///< [m] the sensor's maximum range (rays without a return clear
                                    ///< space up to it)
  double hfov = 90.0 * M_PI / 180;  ///< [rad] horizontal field of view (INI: degrees)
  double vfov = 60.0 * M_PI / 180;  ///< [rad] vertical field of view (INI: degrees)
  int rays_h = 48;                  ///< [-] rays across the horizontal field of view
  int rays_v = 32;                  ///< [-] rays across the vertical field of view
  double rate = 10.0;               ///< [Hz] scans per second
  double noise_std = 0.0;           ///< [m] std. dev. of Gaussian noise on each measured range
  int seed = 1;                     ///< [-] seed of the range noise
  Look look = Look::kForecast;      ///< INI: forecast | travel | camera
  std::string prior = "";     ///< map known before the flight (.bt octomap or primitives .ini,
                              ///< relative to the INI file's folder); empty: none
  double start_bubble = 1.0;  ///< [m] radius around the chaser's start that the collision field
                              ///< counts free while unseen (the drone must leave its start)
  double field_cap = 4.0;     ///< [m] |phi| of both online fields is capped at this value
                              ///< (EsdfOptions::max_distance): a scan's update then costs the
                              ///< cells within it of the change, not whole lines

  /// [m/s] look = travel (and forecast's travel scans) follow the velocity only above this speed.
  static constexpr double kLookTravelMinSpeed = 0.2;

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

const char* toString(MappingOptions::Mode mode);

}  // namespace cinechaser
