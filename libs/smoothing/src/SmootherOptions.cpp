#include <cinechaser/smoothing/SmootherOptions.h>
#include <mrpt/config/CConfigFileBase.h>
#include <mrpt/core/bits_math.h>

#include <cmath>

namespace cinechaser {
namespace {
using LimitPolicy = SmootherOptions::LimitPolicy;
using Method = SmootherOptions::Method;
const ChoiceNames<LimitPolicy> kLimitPolicyNames = {{LimitPolicy::kRescaleTime, "rescale_time"},
                                                    {LimitPolicy::kReport, "report"}};
const ChoiceNames<Method> kMethodNames = {{Method::kActiveSet, "active_set"},
                                          {Method::kAugmentedLagrangian, "augmented_lagrangian"}};
}  // namespace

const char* toString(SmootherOptions::LimitPolicy policy) {
  return choiceName(policy, kLimitPolicyNames);
}

const char* toString(SmootherOptions::Method method) { return choiceName(method, kMethodNames); }

void SmootherOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                         const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(K, int, c, s);
  MRPT_LOAD_CONFIG_VAR(lambda, double, c, s);
  MRPT_LOAD_CONFIG_VAR(jerk_continuity, bool, c, s);
  MRPT_LOAD_CONFIG_VAR(max_speed, double, c, s);
  MRPT_LOAD_CONFIG_VAR(max_acceleration, double, c, s);
  loadChoice(c, s, "limit_policy", limit_policy, kLimitPolicyNames);
  MRPT_LOAD_CONFIG_VAR(max_time_scale, double, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(max_yaw_rate, c, s);
  MRPT_LOAD_CONFIG_VAR(yaw_sample_dt, double, c, s);
  loadChoice(c, s, "method", method, kMethodNames);
  MRPT_LOAD_CONFIG_VAR(max_active_set_iterations, int, c, s);
  MRPT_LOAD_CONFIG_VAR(max_al_iterations, int, c, s);
  MRPT_LOAD_CONFIG_VAR(max_ceres_iterations, int, c, s);
  MRPT_LOAD_CONFIG_VAR(equality_tolerance, double, c, s);
}

void SmootherOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                       const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(K, "[-] polynomial degree of every piece (paper's order K)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(lambda, "[1/s^5] weight of the viewpoint term");
  MRPT_SAVE_CONFIG_VAR_COMMENT(jerk_continuity, "[-] also make jerk continuous at inner knots");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_speed, "[m/s] speed limit (hodograph control points)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_acceleration, "[m/s^2] acceleration limit");
  saveChoice(c, s, "limit_policy", limit_policy, kLimitPolicyNames,
             "[-] " + choiceList(kLimitPolicyNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_time_scale, "[-] largest stretch of the knot times");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("max_yaw_rate", max_yaw_rate, "[deg/s] yaw rate limit");
  MRPT_SAVE_CONFIG_VAR_COMMENT(yaw_sample_dt, "[s] sampling step of the yaw profile");
  saveChoice(c, s, "method", method, kMethodNames, "[-] " + choiceList(kMethodNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_active_set_iterations,
                               "[-] active-set changes before AL fallback");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_al_iterations, "[-] augmented-Lagrangian outer iterations");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_ceres_iterations,
                               "[-] trust-region iterations per Ceres solve of the AL loop");
  MRPT_SAVE_CONFIG_VAR_COMMENT(equality_tolerance, "[m] AL equality tolerance");
}

void SmootherOptions::validate(const std::string& s) const {
  requireOption(K >= 4 && K <= 15, s, "K", K, "must be in [4, 15]");
  requireOption(std::isfinite(lambda) && lambda >= 0, s, "lambda", lambda,
                "must be finite and >= 0");
  requireOption(std::isfinite(max_speed) && max_speed > 0, s, "max_speed", max_speed,
                "must be > 0");
  requireOption(std::isfinite(max_acceleration) && max_acceleration > 0, s, "max_acceleration",
                max_acceleration, "must be > 0");
  requireOption(std::isfinite(max_time_scale) && max_time_scale >= 1, s, "max_time_scale",
                max_time_scale, "must be >= 1");
  requireOption(std::isfinite(max_yaw_rate) && max_yaw_rate > 0, s, "max_yaw_rate",
                mrpt::RAD2DEG(max_yaw_rate), "must be > 0 deg/s");
  // The yaw samples and the iteration caps size loops of every smoothing: bounded.
  requireOption(yaw_sample_dt >= 1e-3 && yaw_sample_dt <= 1, s, "yaw_sample_dt", yaw_sample_dt,
                "must be in [0.001, 1] s");
  requireOption(max_active_set_iterations >= 1 && max_active_set_iterations <= 10000, s,
                "max_active_set_iterations", max_active_set_iterations, "must be in [1, 10000]");
  requireOption(max_al_iterations >= 1 && max_al_iterations <= 10000, s, "max_al_iterations",
                max_al_iterations, "must be in [1, 10000]");
  requireOption(max_ceres_iterations >= 1 && max_ceres_iterations <= 100000, s,
                "max_ceres_iterations", max_ceres_iterations, "must be in [1, 100000]");
  requireOption(
      std::isfinite(equality_tolerance) && equality_tolerance > 0 && equality_tolerance <= 1e-6, s,
      "equality_tolerance", equality_tolerance, "must be in (0, 1e-6]");
}

}  // namespace cinechaser
