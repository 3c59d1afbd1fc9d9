#include "Bernstein.h"

#include <cmath>

namespace cinechaser::bernstein {

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double r = 1.0;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return std::round(r);
}

double fallingFactorial(int K, int j) {
  double r = 1.0;
  for (int i = 0; i < j; ++i) r *= (K - i);
  return r;
}

Eigen::MatrixXd differenceMatrix(int K, int j) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(K + 1 - j, K + 1);
  for (int i = 0; i <= K - j; ++i)
    for (int l = 0; l <= j; ++l) D(i, i + l) = (((j - l) % 2) ? -1.0 : 1.0) * binomial(j, l);
  return D;
}

Eigen::MatrixXd gramMatrix(int m) {
  Eigen::MatrixXd G(m + 1, m + 1);
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= m; ++j)
      G(i, j) = binomial(m, i) * binomial(m, j) / ((2 * m + 1) * binomial(2 * m, i + j));
  return G;
}

Eigen::Vector3d deCasteljau(const Eigen::Matrix3Xd& P, double s) {
  Eigen::Matrix3Xd w = P;
  for (Eigen::Index r = w.cols() - 1; r > 0; --r)
    for (Eigen::Index i = 0; i < r; ++i) w.col(i) = (1.0 - s) * w.col(i) + s * w.col(i + 1);
  return w.col(0);
}

}  // namespace cinechaser::bernstein
