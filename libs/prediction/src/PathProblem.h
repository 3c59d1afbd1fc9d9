#pragma once
// Private: eq. (1) on a concrete path, shared by the Ceres and covariant solvers.
#include <cinechaser/prediction/PredictionOptions.h>
#include <cinechaser/prediction/PredictionResult.h>
#include <cinechaser/world/Esdf.h>
#include <Eigen/Core>

#include <vector>

namespace cinechaser {

struct PathProblem {
  std::vector<Eigen::Vector3d> observations;  ///< x_p,n, oldest first; fit by z_0..z_{n-1}
  std::vector<double> weights;                ///< exp(gamma n), n = 1..
  std::vector<Eigen::Vector3d> z;             ///< path: initial guess in, solution out
  std::vector<char> fixed;                    ///< per path point: held constant (via-points)
  const Esdf* esdf = nullptr;
  double epsilon = 0.5;
  double rho = 0.2;
  bool planar = false;  ///< z-coordinates are held constant
};

struct PathSolveStats {
  int iterations = 0;
  double solve_time = 0;  ///< [s]
  bool converged = false;
};

/// The linear part of eq. (1) over the free points: 1/2 |A xi - b|^2 with normal equations
/// K = A^T A (the same for each axis) and C = A^T b (one column per axis).
struct LinearPrior {
  std::vector<int> free_points;  ///< path index of each free point
  std::vector<int> free_index;   ///< per path point: its free index, or -1 when fixed
  Eigen::MatrixXd K;
  Eigen::MatrixXd C;
};
LinearPrior buildLinearPrior(const PathProblem& problem);

/// The minimiser of the observation and smoothness terms alone (z kept when planar).
std::vector<Eigen::Vector3d> priorOptimum(const PathProblem& problem);

/// The observation and smoothness terms of eq. (1) at `z` (obstacle left 0).
PredictionCost evaluatePriorCost(const PathProblem& problem, const std::vector<Eigen::Vector3d>& z);

/// The terms of eq. (1) at `z`.
PredictionCost evaluateCost(const PathProblem& problem, const std::vector<Eigen::Vector3d>& z);

/// Levenberg-Marquardt (Ceres) on eq. (1); updates problem.z.
PathSolveStats solveWithCeres(PathProblem& problem, const PredictionOptions& options);

/// The paper's covariant update (eq. 3) on eq. (1); problem.z becomes the lowest-cost iterate.
PathSolveStats solveCovariant(PathProblem& problem, const PredictionOptions& options);

}  // namespace cinechaser
