#include "PathProblem.h"

#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/prediction/PredictionCost.h>

namespace cinechaser {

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
  for (const auto& zn : z) c.obstacle += chompCost(p.esdf->distance(toTPoint(zn)), p.epsilon) / p.rho;
  return c;
}

}  // namespace cinechaser
