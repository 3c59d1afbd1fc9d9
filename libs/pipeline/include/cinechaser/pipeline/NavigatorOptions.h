#pragma once
#include <cinechaser/core/Options.h>

#include <string>

namespace cinechaser {

/// Options of the chase navigator, INI section [navigator].
struct NavigatorOptions : public StageOptions {
  /// How the vehicle is commanded (INI: trajectory | setpoint).
  enum class CommandMode { kTrajectory, kSetpoint };

  CommandMode command_mode =
      CommandMode::kTrajectory;  ///< trajectory: send every new reference plan; setpoint: send the
                                 ///< reference state at every step
  double max_pose_age =
      0.5;  ///< [s] a vehicle pose older than this (w.r.t. the navigation time) is an error
  double max_tracking_error =
      2.0;  ///< [m] vehicle-to-reference distance that aborts the chase (0: not checked)
  double finish_delay = -1.0;  ///< [s] the chase ends this long after the target reached the final
                               ///< via-point (< 0: only cancel() ends it)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// INI spelling of a command mode: "trajectory" or "setpoint".
const char* toString(NavigatorOptions::CommandMode mode);

}  // namespace cinechaser
