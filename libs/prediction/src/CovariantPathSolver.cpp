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
  std::vector<int> free_index(n_pts, -1);
  std::vector<int> free_points;
  for (int k = 0; k < n_pts; ++k) {
    if (p.fixed[k]) continue;
    free_index[k] = static_cast<int>(free_points.size());
    free_points.push_back(k);
  }
  const int n_free = static_cast<int>(free_points.size());
  PathSolveStats stats;
  if (n_free == 0) {
    stats.converged = true;
    return stats;
  }

  // Normal equations of the linear rows: K = A^T A, C = A^T b (per axis, same K).
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n_free, n_free);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n_free, 3);
  auto addRow = [&](const int* idx, const double* coef, int len, Eigen::RowVector3d b) {
    for (int i = 0; i < len; ++i)
      if (free_index[idx[i]] < 0) b -= coef[i] * p.z[idx[i]].transpose();
    for (int i = 0; i < len; ++i) {
      const int fi = free_index[idx[i]];
      if (fi < 0) continue;
      C.row(fi) += coef[i] * b;
      for (int j = 0; j < len; ++j) {
        const int fj = free_index[idx[j]];
        if (fj >= 0) K(fi, fj) += coef[i] * coef[j];
      }
    }
  };
  for (int n = 0; n < static_cast<int>(p.observations.size()); ++n) {
    const double s = std::sqrt(p.weights[n]);
    addRow(&n, &s, 1, s * p.observations[n].transpose());
  }
  const double second[3] = {1.0, -2.0, 1.0};
  for (int k = 0; k + 2 < n_pts; ++k) {
    const int idx[3] = {k, k + 1, k + 2};
    addRow(idx, second, 3, Eigen::RowVector3d::Zero());
  }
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
  stats.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace cinechaser
