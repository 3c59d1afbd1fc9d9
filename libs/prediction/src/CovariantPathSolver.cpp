// The paper's covariant update (eq. 3): xi <- xi - alpha (A^T A)^-1 (rho (A^T A xi - A^T b)
// + grad f_obs(xi)), with A, b the observation and second-difference rows of eq. (2) over the
// free points (fixed via-points moved into b) and the exact gradient of the ESDF interpolant.
#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/prediction/PredictionCost.h>
#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "PathProblem.h"

namespace cinechaser {

PathSolveStats solveCovariant(PathProblem& p, const PredictionOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int n_pts = static_cast<int>(p.z.size());
  const LinearPrior lp = buildLinearPrior(p);
  const std::vector<int>& free_points = lp.free_points;
  const int n_free = static_cast<int>(free_points.size());
  PathSolveStats stats;
  if (n_free == 0) {
    stats.converged = true;
    return stats;
  }
  const Eigen::MatrixXd& K = lp.K;
  const Eigen::MatrixXd& C = lp.C;
  const Eigen::LDLT<Eigen::MatrixXd> K_inv(K);

  double fixed_obstacle = 0;
  for (int k = 0; k < n_pts; ++k)
    if (p.fixed[k]) fixed_obstacle += chompCost(p.esdf->distance(toTPoint(p.z[k])), p.epsilon);

  Eigen::MatrixXd Z(n_free, 3), G_obs(n_free, 3);
  for (int f = 0; f < n_free; ++f) Z.row(f) = p.z[free_points[f]].transpose();
  std::vector<Eigen::Vector3d> z = p.z, best_z = p.z;
  double best_cost = std::numeric_limits<double>::infinity();

  for (int it = 0;; ++it) {
    double obstacle = fixed_obstacle;
    for (int f = 0; f < n_free; ++f) {
      Eigen::Vector3d grad;
      const double phi = p.esdf->distanceAndGradient(toTPoint(Z.row(f).transpose()), &grad);
      obstacle += chompCost(phi, p.epsilon);
      G_obs.row(f) = chompCostDerivative(phi, p.epsilon) * grad.transpose();
      z[free_points[f]] = Z.row(f).transpose();
    }
    const PredictionCost prior = evaluatePriorCost(p, z);
    const double cost = prior.observation + prior.smoothness + obstacle / p.rho;
    if (cost < best_cost) {
      best_cost = cost;
      best_z = z;
    }
    if (stats.converged || it >= options.covariant_max_iterations) break;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > options.max_solve_time) break;

    Eigen::MatrixXd step = -options.covariant_step * K_inv.solve(p.rho * (K * Z - C) + G_obs);
    if (p.planar) step.col(2).setZero();
    Z += step;
    stats.iterations = it + 1;
    stats.converged = step.rowwise().norm().maxCoeff() < options.covariant_tolerance;
  }
  p.z = best_z;
  stats.solve_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace cinechaser
