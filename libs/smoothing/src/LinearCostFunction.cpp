#include "LinearCostFunction.h"

#include <stdexcept>

namespace cinechaser {

LinearCostFunction::LinearCostFunction(std::vector<Jacobian> jacobians, Eigen::VectorXd rhs)
    : J_(std::move(jacobians)), rhs_(std::move(rhs)) {
  set_num_residuals(static_cast<int>(rhs_.size()));
  for (const auto& J : J_) {
    if (J.rows() != rhs_.size())
      throw std::invalid_argument("LinearCostFunction: Jacobian rows differ from rhs size");
    mutable_parameter_block_sizes()->push_back(static_cast<int>(J.cols()));
  }
}

bool LinearCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  Eigen::Map<Eigen::VectorXd> r(residuals, rhs_.size());
  r = -rhs_;
  for (std::size_t b = 0; b < J_.size(); ++b) {
    const Eigen::Map<const Eigen::VectorXd> x(parameters[b], J_[b].cols());
    r.noalias() += J_[b] * x;
    if (jacobians && jacobians[b]) {
      Eigen::Map<Jacobian>(jacobians[b], J_[b].rows(), J_[b].cols()) = J_[b];
    }
  }
  return true;
}

}  // namespace cinechaser
