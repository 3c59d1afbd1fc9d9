#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/smoothing/Smoother.h>

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "CorridorQp.h"
#include "YawPlanner.h"

namespace cinechaser {
namespace {

constexpr double kMinInterval = 1e-6;     // [s] shortest accepted piece
constexpr double kMinHalfExtent = 1e-9;   // [m] thinner boxes are degenerate
constexpr double kOrthonormalTol = 1e-6;  // max |R^T R - I| entry
constexpr double kContainTol = 1e-9;      // [m] x0, P1, P2 may be this far outside box 1
constexpr double kRescaleMargin = 1.02;   // stretch a little more than the bound ratio
constexpr int kMaxRescales = 8;

std::string vec(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

/// False (with the status set in r) for bad data.
bool checkInput(const SmootherInput& in, SmootherResult& r) {
  std::ostringstream os;
  auto fail = [&](SmootherStatus s) {
    r.status = s;
    r.message = os.str();
    return false;
  };
  if (!isFinite(in.x0) || !isFinite(in.v0) || !isFinite(in.a0)) {
    os << "initial state is not finite";
    return fail(SmootherStatus::kNonFiniteInput);
  }
  if (in.initial_pitch && !std::isfinite(*in.initial_pitch)) {
    os << "initial pitch is not finite";
    return fail(SmootherStatus::kNonFiniteInput);
  }
  if (in.initial_yaw && !std::isfinite(*in.initial_yaw)) {
    os << "initial yaw is not finite";
    return fail(SmootherStatus::kNonFiniteInput);
  }
  for (std::size_t k = 0; k < in.knots.size(); ++k) {
    if (!std::isfinite(in.knots[k])) {
      os << "knot t_" << k << " = " << in.knots[k] << " is not finite";
      return fail(SmootherStatus::kNonFiniteInput);
    }
  }
  for (std::size_t k = 0; k < in.viewpoints.size(); ++k) {
    if (!isFinite(in.viewpoints[k])) {
      os << "viewpoint v_" << k + 1 << " is not finite";
      return fail(SmootherStatus::kNonFiniteInput);
    }
  }
  for (std::size_t k = 0; k < in.boxes.size(); ++k) {
    const auto& b = in.boxes[k];
    if (!b.center.allFinite() || !b.axes.allFinite() || !b.half_extents.allFinite()) {
      os << "box " << k + 1 << " has a non-finite center, axis or half-extent";
      return fail(SmootherStatus::kNonFiniteInput);
    }
  }
  for (const auto& p : in.target.points()) {
    if (!isFinite(p)) {
      os << "target trajectory has a non-finite point";
      return fail(SmootherStatus::kNonFiniteInput);
    }
  }
  for (std::size_t k = 1; k < in.knots.size(); ++k) {
    if (!(in.knots[k] - in.knots[k - 1] >= kMinInterval)) {
      os << "knots must increase by >= " << kMinInterval << " s: t_" << k - 1 << " = "
         << in.knots[k - 1] << ", t_" << k << " = " << in.knots[k];
      return fail(SmootherStatus::kInvalidKnots);
    }
  }
  for (std::size_t k = 0; k < in.boxes.size(); ++k) {
    const auto& b = in.boxes[k];
    const double ortho =
        (b.axes.transpose() * b.axes - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (b.half_extents.minCoeff() < kMinHalfExtent || ortho > kOrthonormalTol ||
        b.axes.determinant() < 0) {
      os << "box " << k + 1 << " is degenerate: half-extents " << vec(b.half_extents)
         << ", |R^T R - I| = " << ortho << ", det R = " << b.axes.determinant()
         << " (need half-extents >= " << kMinHalfExtent << " m and a rotation)";
      return fail(SmootherStatus::kDegenerateBox);
    }
  }
  const Eigen::Vector3d x0 = toEigen(in.x0);
  if (!in.boxes.front().contains(x0, kContainTol)) {
    os << "initial position " << vec(x0) << " is outside box 1 (local coordinates "
       << vec(in.boxes.front().toLocal(x0)) << ", half-extents "
       << vec(in.boxes.front().half_extents) << ")";
    return fail(SmootherStatus::kInitialStateOutsideCorridor);
  }
  return true;
}

struct Metrics {
  double jerk = 0, waypoint = 0, equality = 0, margin = 0;
};

Metrics measure(const PiecewisePolynomialTrajectory& tr, const SmootherInput& in,
                const CorridorQp& qp, const Eigen::VectorXd& x) {
  Metrics m;
  const Eigen::VectorXd res = qp.A * x - qp.a;
  for (int k = 0; k < qp.N; ++k)
    m.jerk += res.segment(k * qp.piece_rows, qp.jerk_rows).squaredNorm();
  const auto N = tr.numPieces();
  for (std::size_t k = 0; k < N; ++k)
    m.waypoint += (tr.controlPoints(k).col(qp.K) - toEigen(in.viewpoints[k])).squaredNorm();
  const Eigen::Vector3d given[3] = {toEigen(in.x0), toEigen(in.v0), toEigen(in.a0)};
  for (int j = 0; j < 3; ++j)
    m.equality =
        std::max(m.equality, (tr.derivativeInPiece(0, 0.0, j) - given[j]).cwiseAbs().maxCoeff());
  for (std::size_t k = 0; k + 1 < N; ++k)
    for (int j = 0; j <= qp.continuity; ++j)
      m.equality = std::max(m.equality,
                            (tr.derivativeInPiece(k, 1.0, j) - tr.derivativeInPiece(k + 1, 0.0, j))
                                .cwiseAbs()
                                .maxCoeff());
  m.margin = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < N; ++k) {
    const auto& b = in.boxes[k];
    const auto& P = tr.controlPoints(k);
    for (Eigen::Index i = 0; i < P.cols(); ++i)
      m.margin = std::min(m.margin, (b.half_extents - b.toLocal(P.col(i)).cwiseAbs()).minCoeff());
  }
  return m;
}

}  // namespace

std::array<Eigen::Vector3d, 3> initialControlPoints(const Eigen::Vector3d& x0,
                                                    const Eigen::Vector3d& v0,
                                                    const Eigen::Vector3d& a0, double T1, int K) {
  return {x0, x0 + T1 / K * v0, x0 + 2.0 * T1 / K * v0 + T1 * T1 / (K * (K - 1.0)) * a0};
}

const char* toString(SmootherStatus s) {
  switch (s) {
    case SmootherStatus::kOptimal:
      return "optimal";
    case SmootherStatus::kOptimalTimeRescaled:
      return "optimal_time_rescaled";
    case SmootherStatus::kLimitsExceeded:
      return "limits_exceeded";
    case SmootherStatus::kApproximate:
      return "approximate";
    case SmootherStatus::kNotConverged:
      return "not_converged";
    case SmootherStatus::kInfeasible:
      return "infeasible";
    case SmootherStatus::kInvalidKnots:
      return "invalid_knots";
    case SmootherStatus::kNonFiniteInput:
      return "non_finite_input";
    case SmootherStatus::kDegenerateBox:
      return "degenerate_box";
    case SmootherStatus::kInitialStateOutsideCorridor:
      return "initial_state_outside_corridor";
  }
  return "unknown";
}

SmootherResult smooth(const SmootherInput& in, const SmootherOptions& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  const std::size_t N = in.boxes.size();
  if (N == 0 || in.knots.size() != N + 1 || in.viewpoints.size() != N) {
    std::ostringstream os;
    os << "smooth: need N >= 1 boxes, N+1 knots and N viewpoints; got " << N << " boxes, "
       << in.knots.size() << " knots, " << in.viewpoints.size() << " viewpoints";
    throw std::invalid_argument(os.str());
  }
  opt.validate("smoother");

  SmootherResult r;
  auto elapsed = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start)
        .count();
  };
  if (!checkInput(in, r)) {
    r.solve_ms = elapsed();
    return r;
  }

  const int K = opt.K;
  const int continuity = opt.jerk_continuity ? 3 : 2;
  const Eigen::Vector3d x0 = toEigen(in.x0), v0 = toEigen(in.v0), a0 = toEigen(in.a0);
  std::vector<Eigen::Vector3d> viewpoints;
  for (const auto& v : in.viewpoints) viewpoints.push_back(toEigen(v));
  QpSolveOptions qo;
  qo.augmented_lagrangian_first = opt.method == SmootherOptions::Method::kAugmentedLagrangian;
  qo.max_active_set_iterations = opt.max_active_set_iterations;
  qo.max_al_iterations = opt.max_al_iterations;
  qo.max_ceres_iterations = opt.max_ceres_iterations;
  qo.equality_tolerance = opt.equality_tolerance;

  const bool initial_over = v0.norm() > opt.max_speed || a0.norm() > opt.max_acceleration;
  double scale = 1.0;
  bool have = false;  // r holds a usable trajectory
  for (int attempt = 0; attempt <= kMaxRescales; ++attempt) {
    std::vector<double> T(N), knots(N + 1);
    knots[0] = in.knots[0];
    for (std::size_t k = 0; k < N; ++k) {
      T[k] = scale * (in.knots[k + 1] - in.knots[k]);
      knots[k + 1] = in.knots[0] + scale * (in.knots[k + 1] - in.knots[0]);
    }
    // Control points fixed by the initial state must lie in box 1 (convex-hull condition).
    const double T1 = T[0];
    const std::array<Eigen::Vector3d, 3> fixed = initialControlPoints(x0, v0, a0, T1, K);
    const Eigen::Vector3d& P1 = fixed[1];
    const Eigen::Vector3d& P2 = fixed[2];
    if (!in.boxes[0].contains(P1, kContainTol) || !in.boxes[0].contains(P2, kContainTol)) {
      if (have) {  // keep the previous, less stretched solution
        r.message += "; further stretching pushes the initial control points out of box 1";
        break;
      }
      std::ostringstream os;
      os << "initial velocity/acceleration push control points P1 = " << vec(P1)
         << ", P2 = " << vec(P2) << " out of box 1 (T_1 = " << T1 << " s)";
      r.status = SmootherStatus::kInfeasible;
      r.message = os.str();
      break;
    }
    const CorridorQp qp =
        buildCorridorQp(K, continuity, opt.lambda, T, in.boxes, x0, v0, a0, viewpoints);
    const QpSolution sol = solveCorridorQp(qp, qo);
    // A stretched problem keeps nearly the same active bounds: its first guess.
    qo.initial_working_set = sol.working_set;
    r.ceres_iterations += sol.ceres_iterations;
    r.outer_iterations += sol.outer_iterations;
    r.used_fallback = r.used_fallback || sol.used_fallback;
    if (!sol.solved) {
      if (have) {
        r.message += "; the stretched problem was not solved: " + sol.message;
        break;
      }
      r.status = sol.infeasible ? SmootherStatus::kInfeasible : SmootherStatus::kNotConverged;
      r.message = "corridor QP not solved: " + sol.message;
      break;
    }
    std::vector<Eigen::Matrix3Xd> cps;
    for (int k = 0; k < qp.N; ++k) cps.push_back(qp.worldControlPoints(sol.x, k));
    r.trajectory = PiecewisePolynomialTrajectory(knots, std::move(cps));
    have = true;
    const Metrics m = measure(r.trajectory, in, qp, sol.x);
    r.jerk_integral = m.jerk;
    r.waypoint_error = m.waypoint;
    r.objective = m.jerk + opt.lambda * m.waypoint;
    r.equality_residual = m.equality;
    r.containment_margin = m.margin;
    r.max_speed = r.trajectory.hodographBound(1);
    r.max_acceleration = r.trajectory.hodographBound(2);
    r.time_scale = scale;
    r.active_constraints = sol.active;
    r.certified = sol.certified;
    r.kkt_stationarity = sol.stationarity;
    r.message = sol.message;

    const bool within = r.max_speed <= opt.max_speed && r.max_acceleration <= opt.max_acceleration;
    if (within) {
      r.status = scale > 1.0 ? SmootherStatus::kOptimalTimeRescaled : SmootherStatus::kOptimal;
      break;
    }
    r.status = SmootherStatus::kLimitsExceeded;
    std::ostringstream os;
    os << "speed bound " << r.max_speed << " m/s (limit " << opt.max_speed
       << "), acceleration bound " << r.max_acceleration << " m/s^2 (limit " << opt.max_acceleration
       << ") at time scale " << scale;
    if (opt.limit_policy == SmootherOptions::LimitPolicy::kReport) {
      r.message = os.str();
      break;
    }
    if (initial_over) {
      r.message = os.str() + "; the initial state itself exceeds the limits";
      break;
    }
    if (scale >= opt.max_time_scale) {
      r.message = os.str() + "; max_time_scale reached";
      break;
    }
    const double ratio =
        std::max(r.max_speed / opt.max_speed, std::sqrt(r.max_acceleration / opt.max_acceleration));
    scale = std::min(scale * ratio * kRescaleMargin, opt.max_time_scale);
    r.message = os.str();
  }

  if (have) {
    if (!r.certified &&
        (r.status == SmootherStatus::kOptimal || r.status == SmootherStatus::kOptimalTimeRescaled))
      r.status = SmootherStatus::kApproximate;
    const CameraOptions* cam = in.camera;
    const YawPlan yaw = planYaw(r.trajectory, in.target, in.initial_yaw, opt.max_yaw_rate,
                                opt.yaw_sample_dt, cam ? cam->desiredLeft() : 0.0);
    r.yaw = yaw.profile;
    r.yaw_max_rate = yaw.max_rate;
    r.yaw_max_error = yaw.max_error;
    r.yaw_rate_limited = yaw.rate_limited;
    if (cam && cam->gimbal) {
      const YawPlan pitch =
          planPitch(r.trajectory, in.target, in.initial_pitch, cam->gimbal_pitch_min,
                    cam->gimbal_pitch_max, cam->gimbal_rate, opt.yaw_sample_dt, cam->desiredDown());
      r.pitch = pitch.profile;
      r.pitch_max_rate = pitch.max_rate;
      r.pitch_max_error = pitch.max_error;
    }
  }
  r.solve_ms = elapsed();
  return r;
}

}  // namespace cinechaser
