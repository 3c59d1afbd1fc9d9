#pragma once
#include <cinechaser/core/Options.h>

#include <string>

namespace cinechaser {

/// Solver of eq. (1) (INI: ceres | covariant).
enum class PredictionSolver { kCeres, kCovariant };
/// INI spelling of a solver: "ceres" or "covariant".
const char* toString(PredictionSolver solver);

/// Options of the target predictor (paper §III), INI section [prediction].
/// Defaults: the paper's Table II where it gives a value.
class PredictionOptions : public StageOptions {
 public:
  double horizon = 4.0;  ///< [s] H: the forecast covers (t, t+H] (Table II); at most 60 s
  double gamma = 0.1;    ///< [-] observation n (1 = oldest) weighs exp(gamma n) (eq. 1, Table II)
  double rho = 0.2;      ///< [-] the obstacle term weighs 1/rho (eq. 1, Table II)
  int num_observations = 4;  ///< [-] N_o: observations sampled from the buffer (Table II)
  int num_path_points =
      7;  ///< [-] N_T: least number of path points z_n, observations included (Table II)
  double reprediction_tolerance = 1.0;  ///< [m] the loop re-predicts when an observation is this
                                        ///< far from the forecast (Table II)
  double observation_spacing =
      1.0;  ///< [s] time between sampled observations (0: the latest N_o as they come)
  double obstacle_epsilon =
      0.5;  ///< [m] epsilon of the CHOMP hinge f_obs: cost starts below this clearance
  double via_point_radius =
      0.5;  ///< [m] delta: g advances when an observation comes this close to it
  double future_spacing = 1.0;  ///< [-] future point spacing / observed mean step (0: the paper's
                                ///< N_T-N_o points up to g)
  int max_path_points = 32;  ///< [-] cap on the number of path points z_n (spacing grows beyond it)
  bool planar =
      false;  ///< ground target: the path keeps the target's (recency-weighted mean) height
  double stationary_speed = 0.05;  ///< [m/s] below this observed mean speed the forecast holds
  PredictionSolver solver =
      PredictionSolver::kCeres;  ///< ceres (Levenberg-Marquardt) | covariant (the paper's eq. 3)
  int max_iterations = 50;       ///< [-] Ceres iteration cap
  double function_tolerance =
      1e-9;  ///< [-] Ceres stops when the relative cost change is below this
  int covariant_max_iterations = 300;  ///< [-] covariant update cap (the authors ran 100-300)
  double covariant_step = 0.1;  ///< [-] alpha of eq. 3 (1/rho would be a full step on the prior)
  double covariant_tolerance =
      1e-6;                      ///< [m] covariant update stops when no point moves more than this
  double max_solve_time = 0.05;  ///< [s] wall-clock limit of one solve

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& cfg,
                          const std::string& section) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& cfg,
                        const std::string& section) const override;
  void validate(const std::string& section) const override;
};

}  // namespace cinechaser
