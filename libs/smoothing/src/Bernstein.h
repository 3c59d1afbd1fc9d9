#pragma once
// Bernstein (Bezier) helpers shared by the trajectory type and the corridor QP.
#include <Eigen/Core>

namespace cinechaser::bernstein {

/// n choose k as a double (exact for the small degrees used here).
double binomial(int n, int k);

/// K! / (K - j)!: the factor between the j-th derivative and the j-th forward difference.
double fallingFactorial(int K, int j);

/// (K+1-j) x (K+1) matrix D with (D P^T)_i = Delta^j P_i, the j-th forward difference of
/// the control points P_0..P_K.
Eigen::MatrixXd differenceMatrix(int K, int j);

/// (m+1) x (m+1) Gram matrix G_ij = integral over [0,1] of B_{i,m}(s) B_{j,m}(s) ds.
Eigen::MatrixXd gramMatrix(int m);

/// Point of the Bezier curve with control points `P` (columns) at s in [0,1] (de Casteljau).
Eigen::Vector3d deCasteljau(const Eigen::Matrix3Xd& P, double s);

}  // namespace cinechaser::bernstein
