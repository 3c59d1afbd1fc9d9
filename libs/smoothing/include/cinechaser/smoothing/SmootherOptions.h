#pragma once
#include <cinechaser/core/Options.h>

#include <string>

namespace cinechaser {

/// Options of the smooth planner, INI section [smoother] (paper §V, Table II defaults).
/// The corridor half-width r_c belongs to the preplanner, which builds the boxes.
struct SmootherOptions : public StageOptions {
  /// What to do when the optimum exceeds the speed/acceleration limits (INI: rescale_time |
  /// report).
  enum class LimitPolicy { kRescaleTime, kReport };
  /// How the corridor QP is solved (INI: active_set | augmented_lagrangian).
  enum class Method { kActiveSet, kAugmentedLagrangian };

  int K = 6;                      ///< [-] polynomial degree of every piece (paper's order K)
  double lambda = 0.5;            ///< [1/s^5] weight of the viewpoint term sum |x(t_k)-v_k|^2
  bool jerk_continuity = false;   ///< [-] also make jerk continuous at inner knots (C3, else C2)
  double max_speed = 4.0;         ///< [m/s] speed limit, checked on hodograph control points
  double max_acceleration = 5.0;  ///< [m/s^2] acceleration limit, checked the same way
  LimitPolicy limit_policy =
      LimitPolicy::kRescaleTime;  ///< [-] rescale_time (stretch knots, re-solve) or report
  double max_time_scale = 3.0;    ///< [-] largest stretch of the knot times rescaling may apply
  double max_yaw_rate = 1.5707963267948966;  ///< [rad/s] yaw rate limit (INI in deg/s)
  double yaw_sample_dt = 0.02;               ///< [s] sampling step of the yaw profile
  Method method =
      Method::kActiveSet;  ///< [-] active_set or augmented_lagrangian (Ceres inner solves)
  int max_active_set_iterations =
      50;                            ///< [-] active-set changes before falling back to the AL loop
  int max_al_iterations = 40;        ///< [-] augmented-Lagrangian outer iterations
  int max_ceres_iterations = 200;    ///< [-] trust-region iterations per Ceres solve of the
                                     ///< AL loop (the active set's solves take one step)
  double equality_tolerance = 1e-7;  ///< [m] AL loop stops at this equality residual; the
                                     ///< active-set polish then makes them exact

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& cfg,
                          const std::string& section) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& cfg,
                        const std::string& section) const override;
  void validate(const std::string& section) const override;
};

/// INI spelling of a limit policy: "rescale_time" or "report".
const char* toString(SmootherOptions::LimitPolicy policy);
/// INI spelling of a method: "active_set" or "augmented_lagrangian".
const char* toString(SmootherOptions::Method method);

}  // namespace cinechaser
