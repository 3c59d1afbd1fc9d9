#include <cinechaser/prediction/PredictionOptions.h>

#include <cmath>

namespace cinechaser {

namespace {
const ChoiceNames<PredictionSolver> kSolverNames = {{PredictionSolver::kCeres, "ceres"},
                                                    {PredictionSolver::kCovariant, "covariant"}};
}  // namespace

const char* toString(PredictionSolver solver) { return choiceName(solver, kSolverNames); }

void PredictionOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& cfg,
                                           const std::string& section) {
  MRPT_LOAD_CONFIG_VAR(horizon, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(gamma, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(rho, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(num_observations, int, cfg, section);
  MRPT_LOAD_CONFIG_VAR(num_path_points, int, cfg, section);
  MRPT_LOAD_CONFIG_VAR(reprediction_tolerance, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(observation_spacing, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(obstacle_epsilon, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(via_point_radius, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(future_spacing, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(max_path_points, int, cfg, section);
  MRPT_LOAD_CONFIG_VAR(planar, bool, cfg, section);
  MRPT_LOAD_CONFIG_VAR(stationary_speed, double, cfg, section);
  loadChoice(cfg, section, "solver", solver, kSolverNames);
  MRPT_LOAD_CONFIG_VAR(max_iterations, int, cfg, section);
  MRPT_LOAD_CONFIG_VAR(function_tolerance, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(covariant_max_iterations, int, cfg, section);
  MRPT_LOAD_CONFIG_VAR(covariant_step, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(covariant_tolerance, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(max_solve_time, double, cfg, section);
}

void PredictionOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                         const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(horizon, "[s] H: the forecast covers (t, t+H]");
  MRPT_SAVE_CONFIG_VAR_COMMENT(gamma, "[-] observation n (1 = oldest) weighs exp(gamma n)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(rho, "[-] the obstacle term weighs 1/rho");
  MRPT_SAVE_CONFIG_VAR_COMMENT(num_observations, "[-] N_o: observations sampled from the buffer");
  MRPT_SAVE_CONFIG_VAR_COMMENT(num_path_points,
                               "[-] N_T: least number of path points, observations included");
  MRPT_SAVE_CONFIG_VAR_COMMENT(reprediction_tolerance,
                               "[m] re-predict when an observation is this far from the forecast");
  MRPT_SAVE_CONFIG_VAR_COMMENT(observation_spacing,
                               "[s] time between sampled observations (0: latest N_o)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(obstacle_epsilon, "[m] epsilon of the CHOMP hinge");
  MRPT_SAVE_CONFIG_VAR_COMMENT(via_point_radius,
                               "[m] delta: g advances when an observation is this close");
  MRPT_SAVE_CONFIG_VAR_COMMENT(future_spacing,
                               "[-] future point spacing / observed mean step (0: paper's N_T)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_path_points, "[-] cap on the number of path points");
  MRPT_SAVE_CONFIG_VAR_COMMENT(planar, "ground target: keep the path at the target's height");
  MRPT_SAVE_CONFIG_VAR_COMMENT(stationary_speed, "[m/s] below this mean speed the forecast holds");
  saveChoice(c, s, "solver", solver, kSolverNames, choiceList(kSolverNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_iterations, "[-] Ceres iteration cap");
  MRPT_SAVE_CONFIG_VAR_COMMENT(function_tolerance, "[-] Ceres relative cost-change tolerance");
  MRPT_SAVE_CONFIG_VAR_COMMENT(covariant_max_iterations, "[-] covariant update cap");
  MRPT_SAVE_CONFIG_VAR_COMMENT(covariant_step, "[-] alpha of the covariant update (eq. 3)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(covariant_tolerance, "[m] covariant stop: largest point move");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_solve_time, "[s] wall-clock limit of one solve");
}

void PredictionOptions::validate(const std::string& section) const {
  const std::string& s = section;
  auto positive = [&](double v, const char* key) {
    requireOption(std::isfinite(v) && v > 0, s, key, v, "must be finite and > 0");
  };
  auto nonNegative = [&](double v, const char* key) {
    requireOption(std::isfinite(v) && v >= 0, s, key, v, "must be finite and >= 0");
  };
  positive(horizon, "horizon");
  // The forecast and every plan are sampled over the horizon: bound it (the paper uses 4 s).
  requireOption(horizon <= 60, s, "horizon", horizon, "must be <= 60 s");
  nonNegative(gamma, "gamma");
  positive(rho, "rho");
  // Point counts size the solver's problem and iteration caps its loops: both are bounded.
  requireOption(num_observations >= 2 && num_observations <= 1000, s, "num_observations",
                num_observations, "must be in [2, 1000]");
  requireOption(num_path_points > num_observations && num_path_points <= 10000, s,
                "num_path_points", num_path_points,
                "must be > num_observations (N_T > N_o) and <= 10000");
  positive(reprediction_tolerance, "reprediction_tolerance");
  nonNegative(observation_spacing, "observation_spacing");
  positive(obstacle_epsilon, "obstacle_epsilon");
  nonNegative(via_point_radius, "via_point_radius");
  nonNegative(future_spacing, "future_spacing");
  requireOption(max_path_points >= num_path_points && max_path_points <= 10000, s,
                "max_path_points", max_path_points, "must be in [num_path_points, 10000]");
  positive(stationary_speed, "stationary_speed");  // > 0: the times of eq. 7 divide by v_avg
  requireOption(max_iterations >= 1 && max_iterations <= 100000, s, "max_iterations",
                max_iterations, "must be in [1, 100000]");
  positive(function_tolerance, "function_tolerance");
  requireOption(covariant_max_iterations >= 1 && covariant_max_iterations <= 100000, s,
                "covariant_max_iterations", covariant_max_iterations, "must be in [1, 100000]");
  positive(covariant_step, "covariant_step");
  positive(covariant_tolerance, "covariant_tolerance");
  positive(max_solve_time, "max_solve_time");
  requireOption(max_solve_time <= 60, s, "max_solve_time", max_solve_time, "must be <= 60 s");
}

}  // namespace cinechaser
