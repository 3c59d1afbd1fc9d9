// eq. (1) as a Ceres least-squares problem: analytic linear residuals for the observation
// and second-difference terms, an AutoDiff residual on the templated ESDF for f_obs.
#include <ceres/ceres.h>
#include <cinechaser/prediction/PredictionCost.h>

#include <array>
#include <cmath>
#include <memory>

#include "PathProblem.h"

namespace cinechaser {
namespace {

// r = sqrt(w) (z - x).
class ObservationCost final : public ceres::SizedCostFunction<3, 3> {
 public:
  ObservationCost(const Eigen::Vector3d& x, double weight) : x_(x), s_(std::sqrt(weight)) {}
  bool Evaluate(double const* const* params, double* r, double** jac) const override {
    for (int a = 0; a < 3; ++a) r[a] = s_ * (params[0][a] - x_[a]);
    if (jac && jac[0]) {
      for (int i = 0; i < 9; ++i) jac[0][i] = 0.0;
      for (int a = 0; a < 3; ++a) jac[0][4 * a] = s_;
    }
    return true;
  }

 private:
  Eigen::Vector3d x_;
  double s_;
};

// r = z0 - 2 z1 + z2.
class SmoothnessCost final : public ceres::SizedCostFunction<3, 3, 3, 3> {
 public:
  bool Evaluate(double const* const* params, double* r, double** jac) const override {
    for (int a = 0; a < 3; ++a) r[a] = params[0][a] - 2.0 * params[1][a] + params[2][a];
    if (jac) {
      const double coef[3] = {1.0, -2.0, 1.0};
      for (int b = 0; b < 3; ++b) {
        if (!jac[b]) continue;
        for (int i = 0; i < 9; ++i) jac[b][i] = 0.0;
        for (int a = 0; a < 3; ++a) jac[b][4 * a] = coef[b];
      }
    }
    return true;
  }
};

}  // namespace

PathSolveStats solveWithCeres(PathProblem& p, const PredictionOptions& options) {
  const std::size_t n_pts = p.z.size();
  std::vector<std::array<double, 3>> x(n_pts);
  for (std::size_t k = 0; k < n_pts; ++k) x[k] = {p.z[k].x(), p.z[k].y(), p.z[k].z()};

  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.enable_fast_removal = false;
  ceres::Problem problem(po);

  ceres::SubsetManifold keep_height(3, {2});
  SmoothnessCost smoothness;
  ceres::AutoDiffCostFunction<ObstacleResidual, 1, 3> obstacle(
      new ObstacleResidual{p.esdf, p.epsilon, p.rho});
  std::vector<std::unique_ptr<ObservationCost>> observation;
  observation.reserve(p.observations.size());

  bool any_free = false;
  for (std::size_t k = 0; k < n_pts; ++k) {
    problem.AddParameterBlock(x[k].data(), 3);
    if (p.fixed[k]) {
      problem.SetParameterBlockConstant(x[k].data());
      continue;
    }
    any_free = true;
    if (p.planar) problem.SetManifold(x[k].data(), &keep_height);
    problem.AddResidualBlock(&obstacle, nullptr, x[k].data());
  }
  for (std::size_t n = 0; n < p.observations.size(); ++n) {
    observation.push_back(std::make_unique<ObservationCost>(p.observations[n], p.weights[n]));
    problem.AddResidualBlock(observation.back().get(), nullptr, x[n].data());
  }
  for (std::size_t k = 0; k + 2 < n_pts; ++k)
    problem.AddResidualBlock(&smoothness, nullptr, x[k].data(), x[k + 1].data(), x[k + 2].data());

  PathSolveStats stats;
  if (!any_free) {
    stats.converged = true;
    return stats;
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // Sparse normal Cholesky and a small first trust region: fastest on the benchmark scenes
  // (the hinge's linearisation overshoots from large first steps, which get rejected).
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.initial_trust_region_radius = 0.1;
  so.max_num_iterations = options.max_iterations;
  so.max_solver_time_in_seconds = options.max_solve_time;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);

  for (std::size_t k = 0; k < n_pts; ++k) p.z[k] = {x[k][0], x[k][1], x[k][2]};
  stats.iterations = static_cast<int>(summary.iterations.size()) - 1;
  stats.solve_time = summary.total_time_in_seconds;
  stats.converged = summary.termination_type == ceres::CONVERGENCE;
  return stats;
}

}  // namespace cinechaser
