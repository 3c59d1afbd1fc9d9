#include <cinechaser/pipeline/NavigatorOptions.h>

#include <cmath>

namespace cinechaser {
namespace {
using CommandMode = NavigatorOptions::CommandMode;
const ChoiceNames<CommandMode> kCommandModeNames = {{CommandMode::kTrajectory, "trajectory"},
                                                    {CommandMode::kSetpoint, "setpoint"}};
}  // namespace

const char* toString(NavigatorOptions::CommandMode mode) {
  return choiceName(mode, kCommandModeNames);
}

void NavigatorOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                          const std::string& s) {
  loadChoice(c, s, "command_mode", command_mode, kCommandModeNames);
  MRPT_LOAD_CONFIG_VAR(max_pose_age, double, c, s);
  MRPT_LOAD_CONFIG_VAR(max_tracking_error, double, c, s);
  MRPT_LOAD_CONFIG_VAR(finish_delay, double, c, s);
}

void NavigatorOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                        const std::string& s) const {
  saveChoice(
      c, s, "command_mode", command_mode, kCommandModeNames,
      "trajectory: send each new reference plan | setpoint: send the reference state every step");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_pose_age, "[s] a vehicle pose older than this is an error");
  MRPT_SAVE_CONFIG_VAR_COMMENT(
      max_tracking_error,
      "[m] vehicle-to-reference distance that aborts the chase (0: not checked)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(finish_delay,
                               "[s] the chase ends this long after the final via-point is reached "
                               "(<0: only cancel ends it)");
}

void NavigatorOptions::validate(const std::string& s) const {
  requireOption(max_pose_age > 0 && std::isfinite(max_pose_age), s, "max_pose_age", max_pose_age,
                "must be > 0");
  requireOption(max_tracking_error >= 0 && std::isfinite(max_tracking_error), s,
                "max_tracking_error", max_tracking_error, "must be >= 0 (0: not checked)");
  requireOption(std::isfinite(finish_delay), s, "finish_delay", finish_delay,
                "must be finite (< 0: never)");
}

}  // namespace cinechaser
