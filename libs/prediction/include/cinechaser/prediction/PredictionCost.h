#pragma once
// The terms of eq. (1) as they enter the solvers.
#include <cinechaser/world/Esdf.h>

#include <cmath>

namespace cinechaser {

/// CHOMP's obstacle cost (Ratliff et al. 2009, eq. 10) of a clearance phi:
/// eps/2 - phi (phi < 0), (phi - eps)^2 / (2 eps) (0 <= phi < eps), 0 otherwise.
double chompCost(double phi, double epsilon);
/// d chompCost / d phi.
double chompCostDerivative(double phi, double epsilon);

/// sqrt(chompCost(phi)) for any number type: (eps - phi)/sqrt(2 eps) on [0, eps), sqrt(eps/2 - phi)
/// below 0. It is C1 in phi except at phi = eps, and its square is exactly chompCost.
template <typename T>
T chompCostRoot(const T& phi, double epsilon) {
  using std::sqrt;
  const double p = ScalarPart<T>::get(phi);
  if (p >= epsilon) return T(0.0);
  if (p >= 0.0) return (T(epsilon) - phi) * T(1.0 / std::sqrt(2.0 * epsilon));
  return sqrt(T(0.5 * epsilon) - phi);
}

/// Ceres residual of the obstacle term at one path point z: r = sqrt(2/rho * f_obs(phi(z))),
/// so that 1/2 r^2 = f_obs(z)/rho. phi is the ESDF's trilinear interpolant evaluated on the
/// number type (ceres::Jet), so the Jacobian is exact.
struct ObstacleResidual {
  const Esdf* esdf = nullptr;
  double epsilon = 0.5;  ///< [m] hinge width
  double rho = 0.2;      ///< [-] the term weighs 1/rho

  template <typename T>
  bool operator()(const T* z, T* residual) const {
    const T phi = esdf->distance<T>(z);
    residual[0] = T(std::sqrt(2.0 / rho)) * chompCostRoot(phi, epsilon);
    return true;
  }
};

}  // namespace cinechaser
