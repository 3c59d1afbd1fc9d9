#pragma once
// Ceres cost function of an affine residual r = sum_b J_b x_b - rhs, with exact Jacobians.
#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <vector>

namespace cinechaser {

class LinearCostFunction : public ceres::CostFunction {
 public:
  /// jacobians[b] is rows x size_b for parameter block b; rhs has `rows` entries.
  LinearCostFunction(std::vector<Eigen::MatrixXd> jacobians, Eigen::VectorXd rhs);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  /// Mutable access, for re-weighting between Ceres solves (same shapes only).
  Eigen::MatrixXd& jacobian(std::size_t block) { return J_[block]; }
  Eigen::VectorXd& rhs() { return rhs_; }

 private:
  std::vector<Eigen::MatrixXd> J_;
  Eigen::VectorXd rhs_;
};

}  // namespace cinechaser
