#include <cinechaser/prediction/PredictionCost.h>

namespace cinechaser {

double chompCost(double phi, double epsilon) {
  if (phi < 0.0) return 0.5 * epsilon - phi;
  if (phi < epsilon) return (phi - epsilon) * (phi - epsilon) / (2.0 * epsilon);
  return 0.0;
}

double chompCostDerivative(double phi, double epsilon) {
  if (phi < 0.0) return -1.0;
  if (phi < epsilon) return (phi - epsilon) / epsilon;
  return 0.0;
}

}  // namespace cinechaser
