#pragma once
#include <cinechaser/core/Options.h>

#include <algorithm>
#include <cmath>

namespace cinechaser {

/// Options of the receding-horizon loop (paper Alg. 1), INI section [pipeline].
struct PipelineOptions : public StageOptions {
  double replan_period =
      0.2;  ///< [s] replan at least this often (5 Hz); also on every new prediction
  double max_prediction_age = 1.0;  ///< [s] re-predict when the forecast is this old (and when its
                                    ///< error passes the tolerance)
  double target_height = 0.0;       ///< [m] aim point = target position + (0, 0, target_height)
  double time_budget = 0.1;  ///< [s] a replan taking longer is discarded and a fallback engaged
  bool enforce_time_budget =
      true;  ///< apply time_budget (simulations may turn it off to be reproducible on any machine)
  double brake_deceleration = 2.0;  ///< [m/s^2] deceleration of the braking fallback
  double plan_min_clearance =
      0.05;  ///< [m] a plan (new or kept) must keep phi >= this along its remaining path
  double clearance_check_dt = 0.05;  ///< [s] sampling step of the plan clearance checks
  int buffer_size = 400;             ///< [-] observations kept in the buffer
  double max_target_speed = 3.0;     ///< [m/s] an observation farther than max_target_speed*dt +
                                     ///< outlier_margin from the last one is an outlier
  double outlier_margin = 1.0;       ///< [m] see max_target_speed
  int teleport_confirmations = 3;    ///< [-] this many consecutive mutually consistent outliers are
                                     ///< accepted as a target jump (buffer reset)
  double target_lost_timeout = 3.0;  ///< [s] with no observation for this long the target is
                                     ///< reported lost (the forecast is kept)
  double recovery_margin = 5.0 * M_PI / 180;  ///< [rad] (INI: deg) cost = footage: recovery starts
                                              ///< when the observed aim point comes this close
                                              ///< to an image edge (0: once it has left)
  double recovery_window = 0.5;        ///< [s] while recovering, the aim points follow the constant
                                       ///< velocity of the observations of this last span (at least
                                       ///< the last 3); 0: they follow the forecast
  double recovery_deceleration = 1.0;  ///< [m/s^2] cost = footage: recovery also starts when,
                                       ///< braking its motion relative to the target (as
                                       ///< observed) at this rate, the chaser would stop where
                                       ///< the aim point is outside the camera's depression
                                       ///< window; 0: off
  double turn_history = 2.0;  ///< [s] cost = footage, [preplanner] w_travel > 0: the preplanner
                              ///< also gets the observed aim point this long ago (the oldest
                              ///< buffered one when the buffer is shorter), so that the travel
                              ///< term's turn gate sees a turn the target has just made; 0: the
                              ///< forecast alone

  /// [s] the preplanner's wall-clock budget when [preplanner] time_budget = auto: with
  /// enforce_time_budget half the replan period, at most half of time_budget (the other stages
  /// need the rest); without it none (0), so that a run does not depend on the machine.
  double preplanBudget() const {
    return enforce_time_budget ? std::min(0.5 * replan_period, 0.5 * time_budget) : 0.0;
  }

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

}  // namespace cinechaser
