#include "PathProblem.h"

#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/prediction/PredictionCost.h>
#include <Eigen/Cholesky>

#include <cmath>

namespace cinechaser {

LinearPrior buildLinearPrior(const PathProblem& p) {
  LinearPrior lp;
  const int n_pts = static_cast<int>(p.z.size());
  lp.free_index.assign(n_pts, -1);
  for (int k = 0; k < n_pts; ++k) {
    if (p.fixed[k]) continue;
    lp.free_index[k] = static_cast<int>(lp.free_points.size());
    lp.free_points.push_back(k);
  }
  const int n_free = static_cast<int>(lp.free_points.size());
  lp.K = Eigen::MatrixXd::Zero(n_free, n_free);
  lp.C = Eigen::MatrixXd::Zero(n_free, 3);
  auto addRow = [&](const int* idx, const double* coef, int len, Eigen::RowVector3d b) {
    for (int i = 0; i < len; ++i)
      if (lp.free_index[idx[i]] < 0) b -= coef[i] * p.z[idx[i]].transpose();
    for (int i = 0; i < len; ++i) {
      const int fi = lp.free_index[idx[i]];
      if (fi < 0) continue;
      lp.C.row(fi) += coef[i] * b;
      for (int j = 0; j < len; ++j) {
        const int fj = lp.free_index[idx[j]];
        if (fj >= 0) lp.K(fi, fj) += coef[i] * coef[j];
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
  return lp;
}

std::vector<Eigen::Vector3d> priorOptimum(const PathProblem& p) {
  const LinearPrior lp = buildLinearPrior(p);
  std::vector<Eigen::Vector3d> z = p.z;
  if (lp.free_points.empty()) return z;
  const Eigen::MatrixXd Z = lp.K.ldlt().solve(lp.C);
  for (std::size_t f = 0; f < lp.free_points.size(); ++f) {
    Eigen::Vector3d& zk = z[lp.free_points[f]];
    const double height = zk.z();
    zk = Z.row(static_cast<Eigen::Index>(f)).transpose();
    if (p.planar) zk.z() = height;
  }
  return z;
}

PredictionCost evaluatePriorCost(const PathProblem& p, const std::vector<Eigen::Vector3d>& z) {
  PredictionCost c;
  for (std::size_t n = 0; n < p.observations.size(); ++n)
    c.observation += 0.5 * p.weights[n] * (z[n] - p.observations[n]).squaredNorm();
  for (std::size_t n = 0; n + 2 < z.size(); ++n)
    c.smoothness += 0.5 * (z[n] - 2.0 * z[n + 1] + z[n + 2]).squaredNorm();
  return c;
}

PredictionCost evaluateCost(const PathProblem& p, const std::vector<Eigen::Vector3d>& z) {
  PredictionCost c = evaluatePriorCost(p, z);
  for (const auto& zn : z)
    c.obstacle += chompCost(p.esdf->distance(toTPoint(zn)), p.epsilon) / p.rho;
  return c;
}

}  // namespace cinechaser
