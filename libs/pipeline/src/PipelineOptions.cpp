#include <cinechaser/pipeline/PipelineOptions.h>
#include <mrpt/core/bits_math.h>

namespace cinechaser {

void PipelineOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                         const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(replan_period, double, c, s);
  MRPT_LOAD_CONFIG_VAR(max_prediction_age, double, c, s);
  MRPT_LOAD_CONFIG_VAR(target_height, double, c, s);
  MRPT_LOAD_CONFIG_VAR(time_budget, double, c, s);
  MRPT_LOAD_CONFIG_VAR(enforce_time_budget, bool, c, s);
  MRPT_LOAD_CONFIG_VAR(brake_deceleration, double, c, s);
  MRPT_LOAD_CONFIG_VAR(plan_min_clearance, double, c, s);
  MRPT_LOAD_CONFIG_VAR(clearance_check_dt, double, c, s);
  MRPT_LOAD_CONFIG_VAR(buffer_size, int, c, s);
  MRPT_LOAD_CONFIG_VAR(max_target_speed, double, c, s);
  MRPT_LOAD_CONFIG_VAR(outlier_margin, double, c, s);
  MRPT_LOAD_CONFIG_VAR(teleport_confirmations, int, c, s);
  MRPT_LOAD_CONFIG_VAR(target_lost_timeout, double, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(recovery_margin, c, s);
  MRPT_LOAD_CONFIG_VAR(recovery_window, double, c, s);
  MRPT_LOAD_CONFIG_VAR(recovery_deceleration, double, c, s);
  MRPT_LOAD_CONFIG_VAR(turn_history, double, c, s);
}

void PipelineOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                       const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(replan_period,
                               "[s] replan at least this often; also on every new prediction");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_prediction_age, "[s] re-predict when the forecast is this old");
  MRPT_SAVE_CONFIG_VAR_COMMENT(target_height,
                               "[m] aim point = target position + (0,0,target_height)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(time_budget,
                               "[s] a slower replan is discarded and a fallback engaged");
  MRPT_SAVE_CONFIG_VAR_COMMENT(enforce_time_budget,
                               "apply time_budget (off: reproducible simulations)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(brake_deceleration, "[m/s^2] deceleration of the braking fallback");
  MRPT_SAVE_CONFIG_VAR_COMMENT(plan_min_clearance,
                               "[m] plans must keep phi >= this along their remaining path");
  MRPT_SAVE_CONFIG_VAR_COMMENT(clearance_check_dt, "[s] sampling step of plan clearance checks");
  MRPT_SAVE_CONFIG_VAR_COMMENT(buffer_size, "observations kept in the buffer");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_target_speed, "[m/s] speed bound of the outlier gate");
  MRPT_SAVE_CONFIG_VAR_COMMENT(outlier_margin, "[m] margin of the outlier gate");
  MRPT_SAVE_CONFIG_VAR_COMMENT(teleport_confirmations,
                               "consecutive consistent outliers accepted as a target jump");
  MRPT_SAVE_CONFIG_VAR_COMMENT(target_lost_timeout,
                               "[s] no observation for this long: target reported lost");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT(
      "recovery_margin", recovery_margin,
      "[deg] footage: recovery starts this close to an image edge (0: once out)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(recovery_window,
                               "[s] recovering: aim points at the constant velocity of this span");
  MRPT_SAVE_CONFIG_VAR_COMMENT(
      recovery_deceleration,
      "[m/s^2] footage: recovery starts when braking at this rate would leave the window (0: off)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(turn_history,
                               "[s] footage, w_travel > 0: the travel term's turn gate sees the "
                               "target's path this far back");
}

void PipelineOptions::validate(const std::string& s) const {
  requireOption(replan_period > 0, s, "replan_period", replan_period, "must be > 0");
  requireOption(max_prediction_age > 0, s, "max_prediction_age", max_prediction_age, "must be > 0");
  requireOption(std::isfinite(target_height) && target_height >= 0, s, "target_height",
                target_height, "must be >= 0");
  requireOption(time_budget > 0, s, "time_budget", time_budget, "must be > 0");
  requireOption(brake_deceleration > 0, s, "brake_deceleration", brake_deceleration, "must be > 0");
  requireOption(plan_min_clearance >= 0, s, "plan_min_clearance", plan_min_clearance,
                "must be >= 0");
  // Sizes and sampling steps are bounded: each one sizes a buffer or a loop of every replan.
  requireOption(clearance_check_dt >= 1e-3 && clearance_check_dt <= 1, s, "clearance_check_dt",
                clearance_check_dt, "must be in [0.001, 1] s");
  requireOption(buffer_size >= 2 && buffer_size <= 100000, s, "buffer_size", buffer_size,
                "must be in [2, 100000]");
  requireOption(max_target_speed > 0, s, "max_target_speed", max_target_speed, "must be > 0");
  requireOption(outlier_margin > 0, s, "outlier_margin", outlier_margin, "must be > 0");
  requireOption(teleport_confirmations >= 1 && teleport_confirmations <= buffer_size, s,
                "teleport_confirmations", teleport_confirmations, "must be in [1, buffer_size]");
  requireOption(target_lost_timeout > 0, s, "target_lost_timeout", target_lost_timeout,
                "must be > 0");
  requireOption(recovery_margin >= 0 && recovery_margin <= 20 * M_PI / 180, s, "recovery_margin",
                recovery_margin * 180 / M_PI, "must be in [0, 20] deg");
  requireOption(recovery_window >= 0 && recovery_window <= 10, s, "recovery_window",
                recovery_window, "must be in [0, 10] s");
  requireOption(recovery_deceleration >= 0 && recovery_deceleration <= 20, s,
                "recovery_deceleration", recovery_deceleration, "must be in [0, 20] m/s^2");
  requireOption(turn_history >= 0 && turn_history <= 10, s, "turn_history", turn_history,
                "must be in [0, 10] s");
}

}  // namespace cinechaser
