#pragma once
// Ceres cost function of an affine residual r = sum_b J_b x_b - rhs, with exact Jacobians.
#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

namespace cinechaser {

class LinearCostFunction : public ceres::CostFunction {
 public:
  /// Row-major, as Ceres lays out Jacobians: each evaluation copies it whole.
  using Jacobian = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  /// jacobians[b] is rows x size_b for parameter block b; rhs has `rows` entries.
  LinearCostFunction(std::vector<Jacobian> jacobians, Eigen::VectorXd rhs);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  /// Mutable access, for re-weighting between Ceres solves (same shapes only).
  Jacobian& jacobian(std::size_t block) { return J_[block]; }
  Eigen::VectorXd& rhs() { return rhs_; }

 private:
  std::vector<Jacobian> J_;
  Eigen::VectorXd rhs_;
};

}  // namespace cinechaser
