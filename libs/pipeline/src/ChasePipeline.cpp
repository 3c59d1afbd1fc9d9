#include "EscapePath.h"

#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/pipeline/ChasePipeline.h>
#include <cinechaser/world/SegmentClearance.h>
#include <cinechaser/world/Visibility.h>
#include <mrpt/system/CTicTac.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

namespace {
/// [m] an escape ends this far beyond r_safe, so that the next preplan may start there.
constexpr double kEscapeMargin = 0.05;
}  // namespace

void ChaseOptions::load(const mrpt::config::CConfigFileBase& cfg) {
  loadOptionsStrict(pipeline, cfg, "pipeline");
  loadOptionsStrict(prediction, cfg, "prediction");
  loadOptionsStrict(preplanner, cfg, "preplanner");
  loadOptionsStrict(smoother, cfg, "smoother");
  loadOptionsStrict(camera, cfg, "camera");
}

void ChaseOptions::save(mrpt::config::CConfigFileBase& cfg) const {
  pipeline.saveToConfigFile(cfg, "pipeline");
  prediction.saveToConfigFile(cfg, "prediction");
  preplanner.saveToConfigFile(cfg, "preplanner");
  smoother.saveToConfigFile(cfg, "smoother");
  camera.saveToConfigFile(cfg, "camera");
}

ChasePipeline::ChasePipeline(const Esdf& collision, const Esdf& visibility,
                             std::vector<mrpt::math::TPoint3D> via_points, ChaseOptions options,
                             mrpt::system::COutputLogger* logger)
    : collision_(&collision),
      visibility_(&visibility),
      via_points_(std::move(via_points)),
      opts_(std::move(options)),
      logger_(logger) {
  if (collision.empty() || visibility.empty())
    throw std::invalid_argument("ChasePipeline: empty distance field");
  for (std::size_t i = 0; i < via_points_.size(); ++i)
    if (!isFinite(via_points_[i]))
      throw std::invalid_argument("ChasePipeline: via-point " + std::to_string(i) +
                                  " is not finite");
  opts_.pipeline.validate("pipeline");
  opts_.prediction.validate("prediction");
  opts_.preplanner.validate("preplanner");
  opts_.smoother.validate("smoother");
  opts_.camera.validate("camera");
}

void ChasePipeline::reset(Timestamp now, const ChaserState& state) {
  buffer_.clear();
  outliers_.clear();
  rejected_ = 0;
  via_index_ = 0;
  prediction_.reset();
  accumulated_error_ = 0;
  force_prediction_ = true;
  plan_ = ReferencePlan::hover(now, state);
  have_plan_ = false;
  replanned_once_ = false;
  last_replan_ = now;
  recovering_ = false;
  force_replan_ = false;
  recovery_fit_ = false;
}

bool ChasePipeline::addObservation(const TimedPoint& obs) {
  if (!isFinite(obs.position)) {
    ++rejected_;
    return false;
  }
  if (!buffer_.empty() && obs.stamp <= buffer_.back().stamp) {
    ++rejected_;
    return false;
  }
  const auto& po = opts_.pipeline;
  if (!buffer_.empty()) {
    const double dt = secondsBetween(buffer_.back().stamp, obs.stamp);
    const double gate = po.max_target_speed * dt + po.outlier_margin;
    if ((obs.position - buffer_.back().position).norm() > gate) {
      // An outlier, unless it is the start of a consistent jump (the target teleported).
      const bool consistent =
          outliers_.empty() ||
          (obs.position - outliers_.back().position).norm() <=
              po.max_target_speed * secondsBetween(outliers_.back().stamp, obs.stamp) +
                  po.outlier_margin;
      if (!consistent) outliers_.clear();
      outliers_.push_back(obs);
      if (static_cast<int>(outliers_.size()) < po.teleport_confirmations) {
        ++rejected_;
        return false;
      }
      const mrpt::math::TPoint3D from = buffer_.back().position;
      buffer_.assign(outliers_.begin(), outliers_.end());
      outliers_.clear();
      force_prediction_ = true;
      advanceViaPointsAfterJump(from, buffer_.back().position);
      if (logger_)
        logger_->logStr(mrpt::system::LVL_WARN, "target jump accepted; observation buffer reset\n");
      return true;
    }
  }
  outliers_.clear();
  buffer_.push_back(obs);
  while (static_cast<int>(buffer_.size()) > po.buffer_size) buffer_.pop_front();
  // Via-point progress (Alg. 1): g advances when the target comes within delta of it.
  const std::size_t reached =
      advanceViaPoints(obs.position, via_points_, via_index_, opts_.prediction);
  if (reached > via_index_) {
    via_index_ = reached;
    force_prediction_ = true;
  }
  // Accumulated prediction error (Alg. 1).
  if (prediction_ && prediction_->usable()) {
    accumulated_error_ += (obs.position - prediction_->positionAt(obs.stamp)).norm();
  }
  return true;
}

void ChasePipeline::advanceViaPointsAfterJump(const mrpt::math::TPoint3D& from,
                                              const mrpt::math::TPoint3D& to) {
  // The target may have jumped past via-points without coming within via_point_radius of
  // them, and would then be forecast back towards a via-point behind it. It is taken to be on
  // the leg of the route (from, g_i, g_i+1, ...) nearest to its new position, heading to that
  // leg's end; via-points are only ever passed, never revisited.
  const Eigen::Vector3d q = toEigen(to);
  Eigen::Vector3d a = toEigen(from);
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_index = via_index_;
  for (std::size_t i = via_index_; i < via_points_.size(); ++i) {
    const Eigen::Vector3d b = toEigen(via_points_[i]);
    const double len2 = (b - a).squaredNorm();
    const double u = len2 > 0 ? std::clamp((q - a).dot(b - a) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + u * (b - a) - q).norm();
    if (d < best) best = d, best_index = i;
    a = b;
  }
  if (best_index > via_index_ && logger_)
    logger_->logStr(
        mrpt::system::LVL_WARN,
        "target jump passed " + std::to_string(best_index - via_index_) + " via-point(s)\n");
  if (best_index > via_index_) force_prediction_ = true;
  via_index_ = best_index;
}

bool ChasePipeline::targetLost(Timestamp now) const {
  return buffer_.empty() ||
         secondsBetween(buffer_.back().stamp, now) > opts_.pipeline.target_lost_timeout;
}

bool ChasePipeline::predictionDue(Timestamp now) const {
  if (buffer_.size() < 2) return false;
  if (force_prediction_ || !prediction_) return true;
  if (accumulated_error_ > opts_.prediction.reprediction_tolerance) return true;
  return secondsBetween(prediction_time_, now) >= opts_.pipeline.max_prediction_age;
}

void ChasePipeline::runPrediction(Timestamp now, StepReport& report) {
  PredictionInput in;
  in.observations.assign(buffer_.begin(), buffer_.end());
  in.via_points = via_points_;
  in.via_point_index = via_index_;
  in.esdf = prediction_field_ ? prediction_field_ : collision_;
  in.t = now;
  // Without enforce_time_budget the solve is bounded by its iteration caps (and the largest
  // valid wall-clock limit, 60 s, as a last guard), so that a run does not depend on the
  // machine's load, as with the preplanner's budget.
  PredictionOptions popts = opts_.prediction;
  if (!opts_.pipeline.enforce_time_budget) popts.max_solve_time = 60.0;
  mrpt::system::CTicTac tic;
  PredictionResult res = predictTarget(in, popts);
  report.prediction_ms = 1e3 * tic.Tac();
  timelog_.registerUserMeasure("prediction", report.prediction_ms * 1e-3);
  via_index_ = std::max(via_index_, res.via_point_index);
  if (!res.usable()) {
    report.status = ReplanStatus::kNoForecast;
    report.message = std::string("prediction: ") + toString(res.status) + " (" + res.message + ")";
    report.prediction = std::move(res);
    return;
  }
  prediction_ = res;
  prediction_time_ = now;
  accumulated_error_ = 0;
  force_prediction_ = false;
  report.new_prediction = true;
  report.prediction = std::move(res);
}

mrpt::math::TPoint3D ChasePipeline::aimAt(Timestamp t) const {
  mrpt::math::TPoint3D p;
  if (recovering_ && recovery_fit_)
    p = toTPoint(recovery_origin_ + secondsBetween(recovery_stamp_, t) * recovery_velocity_);
  else
    p = prediction_->positionAt(t);
  p.z += opts_.pipeline.target_height;
  return p;
}

void ChasePipeline::fitRecoveryMotion() {
  recovery_fit_ = fitObservedMotion(recovery_origin_, recovery_velocity_);
  if (recovery_fit_) recovery_stamp_ = buffer_.back().stamp;
}

bool ChasePipeline::fitObservedMotion(Eigen::Vector3d& origin, Eigen::Vector3d& velocity) const {
  // p(t) = origin + velocity (t - t_last): the target's motion as observed, where the forecast
  // may have just failed.
  const auto& po = opts_.pipeline;
  if (!(po.recovery_window > 0) || buffer_.size() < 2) return false;
  const Timestamp last = buffer_.back().stamp;
  std::size_t first = buffer_.size() - std::min<std::size_t>(3, buffer_.size());
  while (first > 0 && secondsBetween(buffer_[first - 1].stamp, last) <= po.recovery_window) --first;
  const std::size_t n = buffer_.size() - first;
  double st = 0, stt = 0;
  Eigen::Vector3d sp = Eigen::Vector3d::Zero(), stp = Eigen::Vector3d::Zero();
  for (std::size_t i = first; i < buffer_.size(); ++i) {
    const double t = secondsBetween(last, buffer_[i].stamp);  // <= 0
    const Eigen::Vector3d p = toEigen(buffer_[i].position);
    st += t, stt += t * t, sp += p, stp += t * p;
  }
  const double det = static_cast<double>(n) * stt - st * st;
  if (!(det > 1e-12)) return false;
  Eigen::Vector3d v = (static_cast<double>(n) * stp - st * sp) / det;
  if (v.norm() > po.max_target_speed) v *= po.max_target_speed / v.norm();
  velocity = v;
  origin = (sp - st * v) / static_cast<double>(n);
  return true;
}

bool ChasePipeline::brakingLeavesWindow(const ChaserState& s,
                                        const mrpt::math::TPoint3D& aim) const {
  const double a = opts_.pipeline.recovery_deceleration;
  Eigen::Vector3d origin, target_velocity;
  if (!(a > 0) || !fitObservedMotion(origin, target_velocity)) return false;
  const Eigen::Vector3d closing = s.velocity - target_velocity;
  const double speed = closing.norm();
  if (!(speed > 0)) return false;
  // Stopping distance v^2 / (2 a) along the relative velocity.
  const Eigen::Vector3d stop = s.position + closing * (speed / (2 * a));
  const auto [lo, hi] = opts_.camera.depressionWindow();
  const double dep = depression(toTPoint(stop), aim);
  return dep < lo || dep > hi;
}

void ChasePipeline::updateFraming(Timestamp now, StepReport& report) {
  // Recovery (cost = footage): when the last observed aim point comes within recovery_margin
  // of an image edge of the current reference, or leaves the image, the target has left its
  // forecast; re-predict and replan at once, towards the target's motion as observed. Also
  // when the chaser closes in on the target faster than it can brake inside the depression
  // window (the target has stopped): the jerk-minimal replan needs that distance to stop.
  if (opts_.preplanner.cost != PreplanOptions::CostVariant::kFootage || buffer_.empty()) {
    recovering_ = false;
    return;
  }
  const ChaserState s = plan_.stateAt(now);
  mrpt::math::TPoint3D aim = buffer_.back().position;
  aim.z += opts_.pipeline.target_height;
  const CameraOptions& cam = opts_.camera;
  const bool framed = inFieldOfView(cam, toTPoint(s.position), s.yaw, cam.pitchOf(s.pitch), aim,
                                    opts_.pipeline.recovery_margin) &&
                      !brakingLeavesWindow(s, aim);
  if (!framed && !recovering_) {
    report.recovery_started = true;
    force_prediction_ = true;
    force_replan_ = true;
    if (logger_)
      logger_->logStr(mrpt::system::LVL_INFO,
                      "target at the image edge or out of frame: recovering the framing\n");
  }
  recovering_ = !framed;
  if (recovering_) fitRecoveryMotion();
  report.recovering = recovering_;
}

bool ChasePipeline::mapChanged(Timestamp now, const Esdf& collision, const Esdf& visibility) {
  if (collision.empty() || visibility.empty())
    throw std::invalid_argument("ChasePipeline::mapChanged: empty field");
  collision_ = &collision;
  visibility_ = &visibility;
  if (!have_plan_ || plan_.minClearance(*collision_, now, opts_.pipeline.clearance_check_dt) >=
                         opts_.preplanner.r_safe)
    return false;
  force_replan_ = true;
  return true;
}

StepReport ChasePipeline::step(Timestamp now) {
  StepReport report;
  updateFraming(now, report);
  if (predictionDue(now)) runPrediction(now, report);
  const bool periodic = force_replan_ || !replanned_once_ ||
                        secondsBetween(last_replan_, now) >= opts_.pipeline.replan_period - 1e-9;
  if (!prediction_ || !(report.new_prediction || periodic)) {
    // Nothing to plan yet (or not due). Keep the plan only while it stays clear.
    if (have_plan_ && plan_.minClearance(*collision_, now, opts_.pipeline.clearance_check_dt) <
                          opts_.pipeline.plan_min_clearance) {
      engageFallback(now, plan_.stateAt(now), ReplanStatus::kPlanLostClearance,
                     "current plan lost its clearance", report);
    }
    return report;
  }
  replan(now, report);
  return report;
}

void ChasePipeline::replan(Timestamp now, StepReport& report) {
  mrpt::system::CTicTac total;
  report.replanned = true;
  replanned_once_ = true;
  last_replan_ = now;
  force_replan_ = false;
  const ChaserState state = plan_.stateAt(now);
  const int N = opts_.preplanner.N;
  const double H = opts_.prediction.horizon;

  PreplanInput pin;
  pin.chaser = {state.position.x(), state.position.y(), state.position.z()};
  for (int k = 1; k <= N; ++k) pin.targets.push_back(aimAt(addSeconds(now, k * H / N)));
  pin.collision = collision_;
  pin.visibility = visibility_;
  pin.target_start = aimAt(now);
  if (opts_.preplanner.w_travel > 0 && opts_.pipeline.turn_history > 0 && !buffer_.empty()) {
    // The observed aim point turn_history ago (the oldest one when the buffer is shorter).
    auto past = buffer_.begin();
    while (std::next(past) != buffer_.end() &&
           secondsBetween(std::next(past)->stamp, now) >= opts_.pipeline.turn_history)
      ++past;
    pin.target_past = past->position;
    pin.target_past->z += opts_.pipeline.target_height;
  }
  pin.camera = &opts_.camera;
  pin.recovering = recovering_;
  if (have_plan_ && plan_.kind() == ReferencePlan::Kind::kSmooth) {
    // The current plan where it overlaps the new one (consistency term).
    for (int k = 1; k <= N; ++k) {
      const Timestamp tk = addSeconds(now, k * H / N);
      if (secondsBetween(plan_.start(), tk) <= plan_.duration() + 1e-9)
        pin.previous.emplace_back(toTPoint(plan_.stateAt(tk).position));
      else
        pin.previous.emplace_back(std::nullopt);
    }
  }
  report.aim_points = pin.targets;
  mrpt::system::CTicTac tic;
  PreplanOptions preplan_options = opts_.preplanner;
  preplan_options.time_budget = preplan_options.budgetSeconds(opts_.pipeline.preplanBudget());
  PreplanResult pre = preplan(pin, preplan_options);
  report.preplanning_ms = 1e3 * tic.Tac();
  timelog_.registerUserMeasure("preplanning", report.preplanning_ms * 1e-3);
  const bool pre_ok = pre.usable();
  const std::string pre_status = pre.statusString();
  report.preplan = std::move(pre);
  if (!pre_ok) {
    report.total_ms = report.prediction_ms + 1e3 * total.Tac();
    if (report.preplan->status == PreplanStatus::kHoldUnsafeStart &&
        escapeUnsafeStart(now, state, "preplan: " + pre_status, report))
      return;
    if (report.preplan->status == PreplanStatus::kHoldNoPath && !report.preplan->budget_limited &&
        escapeToView(now, state, "preplan: " + pre_status, report))
      return;
    // A preplan whose budget ran out before any path is a replan over its time budget.
    engageFallback(now, state,
                   report.preplan->budget_limited ? ReplanStatus::kOverTimeBudget
                                                  : ReplanStatus::kPreplanFailed,
                   "preplan: " + pre_status, report);
    return;
  }

  SmootherInput sin;
  sin.x0 = pin.chaser;
  sin.v0 = {state.velocity.x(), state.velocity.y(), state.velocity.z()};
  sin.a0 = {state.acceleration.x(), state.acceleration.y(), state.acceleration.z()};
  sin.knots.push_back(0.0);
  for (int k = 1; k <= N; ++k) sin.knots.push_back(k * H / N);
  sin.viewpoints = report.preplan->viewpoints;
  sin.boxes = report.preplan->corridors;
  report.first_corridor_extended = extendFirstCorridor(sin, H / N, report);
  {
    std::vector<double> tt;
    std::vector<mrpt::math::TPoint3D> pp;
    const int samples = std::max(2, static_cast<int>(std::ceil(H / 0.1)) + 1);
    for (int i = 0; i < samples; ++i) {
      const double t = H * i / (samples - 1);
      tt.push_back(t);
      pp.push_back(aimAt(addSeconds(now, t)));
    }
    sin.target = PiecewiseLinearTrajectory(std::move(tt), std::move(pp));
  }
  sin.initial_yaw = state.yaw;
  sin.camera = &opts_.camera;
  sin.initial_pitch = state.pitch;
  tic.Tic();
  SmootherResult sm = smooth(sin, opts_.smoother);
  report.smoothing_ms = 1e3 * tic.Tac();
  timelog_.registerUserMeasure("smoothing", report.smoothing_ms * 1e-3);
  report.total_ms = report.prediction_ms + 1e3 * total.Tac();
  timelog_.registerUserMeasure("total", report.total_ms * 1e-3);
  const bool sm_ok = sm.usable();
  const std::string sm_status =
      std::string(toString(sm.status)) + (sm.message.empty() ? "" : " (" + sm.message + ")");
  if (sm_ok) {
    ReferencePlan candidate = ReferencePlan::smooth(now, sm.trajectory, sm.yaw, sm.pitch);
    report.smoothing = std::move(sm);
    if (forced_failure_ || (opts_.pipeline.enforce_time_budget &&
                            report.total_ms > 1e3 * opts_.pipeline.time_budget)) {
      std::ostringstream os;
      if (forced_failure_)
        os << "injected fault: replan result discarded as over its time budget (took "
           << report.total_ms << " ms)";
      else
        os << "replan took " << report.total_ms << " ms > budget "
           << 1e3 * opts_.pipeline.time_budget << " ms";
      engageFallback(now, state,
                     forced_failure_ ? ReplanStatus::kInjectedFault : ReplanStatus::kOverTimeBudget,
                     os.str(), report);
      return;
    }
    const double clearance =
        candidate.minClearance(*collision_, now, opts_.pipeline.clearance_check_dt);
    if (clearance < opts_.pipeline.plan_min_clearance) {
      std::ostringstream os;
      os << "smoothed plan clearance " << clearance << " m < " << opts_.pipeline.plan_min_clearance
         << " m";
      engageFallback(now, state, ReplanStatus::kPlanUnsafe, os.str(), report);
      return;
    }
    plan_ = std::move(candidate);
    have_plan_ = true;
    report.adopted = true;
    report.status = ReplanStatus::kOk;
    report.message.clear();  // a failed re-prediction before it is not the outcome
    return;
  }
  report.smoothing = std::move(sm);
  engageFallback(now, state, ReplanStatus::kSmootherFailed, "smoother: " + sm_status, report);
}

bool ChasePipeline::extendFirstCorridor(SmootherInput& in, double T1, StepReport& report) const {
  // The initial state fixes the first three Bezier control points of piece 1 (the smoother's
  // initialControlPoints). When they leave box 1 (the preplanner's box is only r_c wide), box 1
  // is grown along its own axes to hold them, and kept only if the grown box is certified
  // collision-free.
  if (in.boxes.empty()) return false;
  const std::array<Eigen::Vector3d, 3> fixed =
      initialControlPoints(toEigen(in.x0), toEigen(in.v0), toEigen(in.a0), T1, opts_.smoother.K);
  OrientedBox box = in.boxes.front();
  constexpr double kInset = 0.02;  // [m] fixed points are kept this far inside the grown faces
  Eigen::Vector3d lo = -box.half_extents, hi = box.half_extents;
  bool grow = false;
  for (const Eigen::Vector3d& q : fixed) {
    const Eigen::Vector3d l = box.toLocal(q);
    for (int a = 0; a < 3; ++a) {
      if (l(a) - kInset < lo(a)) lo(a) = l(a) - kInset, grow = true;
      if (l(a) + kInset > hi(a)) hi(a) = l(a) + kInset, grow = true;
    }
  }
  if (!grow) return false;
  OrientedBox grown = box;
  grown.center = box.fromLocal(0.5 * (lo + hi));
  grown.half_extents = 0.5 * (hi - lo);
  const BoxClearance c = certifyBoxClearance(*collision_, grown, opts_.pipeline.plan_min_clearance);
  if (!c.certified) {
    report.detail = "first corridor could not be grown to hold the initial state";
    return false;
  }
  in.boxes.front() = grown;
  return true;
}

bool ChasePipeline::escapeUnsafeStart(Timestamp now, const ChaserState& state,
                                      const std::string& why, StepReport& report) {
  // The path (escapePath: it bends round corners where no straight line up the gradient is
  // clear) ends at phi >= r_safe + kEscapeMargin and never gets closer to obstacles than the
  // start; failing that, than plan_min_clearance.
  const double phi0 = collision_->distance(toTPoint(state.position));
  EscapeSearch search;
  search.goal = opts_.preplanner.r_safe + kEscapeMargin;
  for (const double level : {phi0, opts_.pipeline.plan_min_clearance}) {
    if (level > phi0) continue;
    search.level = level;
    if (escape(now, state, search, why, "out of r_safe", report)) return true;
  }
  return false;
}

bool ChasePipeline::escapeToView(Timestamp now, const ChaserState& state, const std::string& why,
                                 StepReport& report) {
  // No graph path from v_0 (e.g. the chaser hovers round a corner from the target, every
  // straight edge to a viewpoint cutting the corner): fly, with the clearance a graph edge keeps
  // (or, from closer, the start's), to the nearest point at least r_safe + kEscapeMargin clear
  // that sees the aim point from [d_l, d_u], within the viewpoints' altitude bounds.
  constexpr double kStep = 0.1, kRadius = 3.0;  // [m] a coarser, wider lattice than out of r_safe
  const PreplanOptions& po = opts_.preplanner;
  const mrpt::math::TPoint3D aim = aimAt(now);
  const Eigen::Vector3d a = toEigen(aim);
  // No point of the lattice's box inside the altitude bounds can be within d_u of the aim point:
  // the search cannot succeed (e.g. the target is far away or far above).
  Eigen::Vector3d lo = state.position.array() - kRadius, hi = state.position.array() + kRadius;
  lo.z() = std::max(lo.z(), po.min_altitude);
  hi.z() = std::min(hi.z(), po.max_altitude);
  if (!(lo.z() <= hi.z()) || (a.cwiseMax(lo).cwiseMin(hi) - a).norm() > po.d_u) return false;
  EscapeSearch search;
  search.step = kStep;
  search.radius = kRadius;
  search.goal = po.r_safe + kEscapeMargin;
  search.level = std::min(po.r_safe, collision_->distance(toTPoint(state.position)));
  search.accept = [&](const Eigen::Vector3d& q) {
    const double d = (q - a).norm();
    return d >= po.d_l && d <= po.d_u && q.z() >= po.min_altitude && q.z() <= po.max_altitude &&
           visibility(*visibility_, toTPoint(q), aim) > po.visibility_threshold;
  };
  return escape(now, state, search, why, "to a view of the target", report);
}

bool ChasePipeline::escape(Timestamp now, const ChaserState& state, EscapeSearch search,
                           const std::string& why, const char* goal, StepReport& report) {
  // At rest only (a moving chaser brakes first).
  constexpr double kSpeed = 0.5, kMinPiece = 0.5;  // [m/s], [s]
  if (state.velocity.norm() > 1e-3 || !(collision_->distance(toTPoint(state.position)) > 0))
    return false;
  search.level -= 1e-6;
  const std::vector<Eigen::Vector3d> path = escapePath(*collision_, state.position, search);
  if (path.size() < 2) return false;
  // Rest to rest along each straight piece: quintic Beziers with their first and last three
  // control points coincident (C2 at the joints, where the chaser stops).
  std::vector<double> knots{0.0};
  std::vector<Eigen::Matrix3Xd> pieces;
  double length = 0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    length += len;
    knots.push_back(knots.back() + std::max(kMinPiece, 1.875 * len / kSpeed));
    Eigen::Matrix3Xd cp(3, 6);
    for (int c = 0; c < 6; ++c) cp.col(c) = c < 3 ? path[i] : path[i + 1];
    pieces.push_back(std::move(cp));
  }
  const double T = knots.back();
  ReferencePlan candidate =
      ReferencePlan::smooth(now, PiecewisePolynomialTrajectory(std::move(knots), std::move(pieces)),
                            YawProfile({0.0, T}, {state.yaw, state.yaw}),
                            YawProfile({0.0, T}, {state.pitch, state.pitch}));
  if (candidate.minClearance(*collision_, now, opts_.pipeline.clearance_check_dt) <
      search.level - 1e-6)
    return false;
  plan_ = std::move(candidate);
  have_plan_ = true;
  report.fallback = StepReport::Fallback::kEscape;
  std::ostringstream os;
  os << why << "; fallback: escape " << goal << ", " << length << " m in " << path.size() - 1
     << " straight piece(s) to phi = " << collision_->distance(toTPoint(path.back()))
     << " m, never below " << std::max(search.level, 0.0) << " m";
  report.status = ReplanStatus::kPreplanFailed;
  report.message = os.str();
  if (logger_) logger_->logStr(mrpt::system::LVL_WARN, report.message + "\n");
  return true;
}

void ChasePipeline::engageFallback(Timestamp now, const ChaserState& state, ReplanStatus status,
                                   const std::string& why, StepReport& report) {
  const auto& po = opts_.pipeline;
  if (have_plan_ && plan_.kind() == ReferencePlan::Kind::kSmooth &&
      secondsBetween(plan_.start(), now) < plan_.duration() &&
      plan_.minClearance(*collision_, now, po.clearance_check_dt) >= po.plan_min_clearance) {
    report.fallback = StepReport::Fallback::kKeepLastPlan;
  } else if (state.velocity.norm() > 1e-6) {
    plan_ = ReferencePlan::brake(now, state, po.brake_deceleration);
    have_plan_ = false;
    report.fallback = StepReport::Fallback::kBrake;
  } else {
    plan_ = ReferencePlan::hover(now, state);
    have_plan_ = false;
    report.fallback = StepReport::Fallback::kHover;
  }
  report.status = status;
  report.message = why + (report.detail.empty() ? "" : " [" + report.detail + "]") +
                   "; fallback: " + toString(report.fallback);
  if (logger_) logger_->logStr(mrpt::system::LVL_WARN, report.message + "\n");
}

}  // namespace cinechaser
