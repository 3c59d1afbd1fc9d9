#include <cinechaser/pipeline/ChaseNavigator.h>

#include <algorithm>
#include <sstream>

namespace cinechaser {

const char* toString(ChaseEndReason r) {
  switch (r) {
    case ChaseEndReason::kCompleted:
      return "completed";
    case ChaseEndReason::kCancelled:
      return "cancelled";
    case ChaseEndReason::kError:
      return "error";
  }
  return "?";
}

const char* toString(ChaseNavigator::State s) {
  switch (s) {
    case ChaseNavigator::State::kIdle:
      return "idle";
    case ChaseNavigator::State::kChasing:
      return "chasing";
    case ChaseNavigator::State::kSuspended:
      return "suspended";
    case ChaseNavigator::State::kError:
      return "error";
  }
  return "?";
}

const char* toString(ChaseNavigator::ErrorCode e) {
  switch (e) {
    case ChaseNavigator::ErrorCode::kNone:
      return "none";
    case ChaseNavigator::ErrorCode::kVehicleState:
      return "vehicle_state";
    case ChaseNavigator::ErrorCode::kStalePose:
      return "stale_pose";
    case ChaseNavigator::ErrorCode::kTrackingError:
      return "tracking_error";
    case ChaseNavigator::ErrorCode::kCommandRejected:
      return "command_rejected";
    case ChaseNavigator::ErrorCode::kException:
      return "exception";
  }
  return "?";
}

ChaseNavigator::ChaseNavigator(ChaseVehicle& vehicle, ObstacleSource& obstacles,
                               TargetSource& target)
    : mrpt::system::COutputLogger("ChaseNavigator"),
      vehicle_(vehicle),
      obstacles_(obstacles),
      target_(target) {
  logging_enable_console_output =
      false;  // libraries do not print; register a callback to see the log
}

ChaseNavigator::~ChaseNavigator() = default;

void ChaseNavigator::requireState(const char* command, std::initializer_list<State> legal) const {
  if (std::find(legal.begin(), legal.end(), state_) != legal.end()) return;
  std::ostringstream os;
  os << "ChaseNavigator::" << command << "(): illegal in state " << toString(state_)
     << " (legal in:";
  for (State s : legal) os << " " << toString(s);
  os << ")";
  throw IllegalTransition(os.str());
}

void ChaseNavigator::requireInitialized(const char* command) const {
  if (!initialized_)
    throw IllegalTransition(std::string("ChaseNavigator::") + command + "(): illegal in state " +
                            toString(state_) + " before initialize()");
}

void ChaseNavigator::loadConfigFile(const mrpt::config::CConfigFileBase& cfg) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireState("loadConfigFile", {State::kIdle});
  ChaseOptions chase;
  chase.load(cfg);
  NavigatorOptions nav;
  loadOptionsStrict(nav, cfg, "navigator");
  chase_opts_ = chase;
  nav_opts_ = nav;
}

void ChaseNavigator::saveConfigFile(mrpt::config::CConfigFileBase& cfg) const {
  chase_opts_.save(cfg);
  nav_opts_.saveToConfigFile(cfg, "navigator");
}

void ChaseNavigator::setOptions(const ChaseOptions& chase, const NavigatorOptions& navigator) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireState("setOptions", {State::kIdle});
  chase.pipeline.validate("pipeline");
  chase.prediction.validate("prediction");
  chase.preplanner.validate("preplanner");
  chase.smoother.validate("smoother");
  navigator.validate("navigator");
  chase_opts_ = chase;
  nav_opts_ = navigator;
}

void ChaseNavigator::setEventListener(ChaseEventListener* listener) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  listener_ = listener;
}

void ChaseNavigator::initialize() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireState("initialize", {State::kIdle});
  if (obstacles_.collisionField().empty() || obstacles_.visibilityField().empty() ||
      obstacles_.predictionField().empty())
    throw std::invalid_argument(
        "ChaseNavigator::initialize(): the obstacle source has an empty distance field");
  nav_opts_.validate("navigator");
  initialized_ = true;
  logStr(mrpt::system::LVL_INFO, "initialized\n");
}

bool ChaseNavigator::startChase(const std::vector<mrpt::math::TPoint3D>& via_points) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireInitialized("startChase");
  requireState("startChase", {State::kIdle});
  for (std::size_t i = 0; i < via_points.size(); ++i)
    if (!isFinite(via_points[i]))
      throw std::invalid_argument("ChaseNavigator::startChase(): via-point " + std::to_string(i) +
                                  " is not finite");
  const Timestamp now = vehicle_.navigationTime();
  via_points_ = via_points;
  via_offset_ = via_reached_ = 0;
  completed_at_.reset();
  target_seen_ = target_lost_ = false;
  chase_start_ = now;
  error_ = {};
  last_report_.reset();
  mrpt::poses::CPose3D pose;
  if (readVehicle(now, pose)) {
    newPipeline(now, pose, {});
    state_ = State::kChasing;
    pending_.push_back([this, now] {
      if (listener_) listener_->onChaseStarted(now);
    });
    logStr(mrpt::system::LVL_INFO,
           "chase started through " + std::to_string(via_points_.size()) + " via-points\n");
    if (!command(now, true))
      fail(now, ErrorCode::kCommandRejected, "the vehicle rejected the first reference");
  }
  dispatchEvents();
  return state_ == State::kChasing;
}

void ChaseNavigator::newPipeline(Timestamp now, const mrpt::poses::CPose3D& pose,
                                 const std::vector<TimedPoint>& history) {
  via_offset_ = via_reached_;
  std::vector<mrpt::math::TPoint3D> remaining(
      via_points_.begin() + static_cast<std::ptrdiff_t>(via_offset_), via_points_.end());
  pipeline_ =
      std::make_unique<ChasePipeline>(obstacles_.collisionField(), obstacles_.visibilityField(),
                                      std::move(remaining), chase_opts_, this);
  ChaserState start;
  start.position = {pose.x(), pose.y(), pose.z()};
  start.yaw = pose.yaw();
  start.pitch = chase_opts_.camera.pitch_down;  // the gimbal restarts from its initial pitch
  if (&obstacles_.predictionField() != &obstacles_.collisionField())
    pipeline_->setPredictionField(obstacles_.predictionField());
  pipeline_->reset(now, start);
  pipeline_->setForcedReplanFailure(forced_failure_);
  for (const auto& o : history) pipeline_->addObservation(o);
  commanded_ = pipeline_->plan();
}

bool ChaseNavigator::readVehicle(Timestamp now, mrpt::poses::CPose3D& pose) {
  mrpt::math::TTwist3D twist;
  Timestamp stamp{};
  if (!vehicle_.getCurrentPoseAndTwist(pose, twist, stamp)) {
    fail(now, ErrorCode::kVehicleState, "getCurrentPoseAndTwist() failed");
    return false;
  }
  const double age = secondsBetween(stamp, now);
  if (age > nav_opts_.max_pose_age) {
    std::ostringstream os;
    os << "vehicle pose is " << age << " s old > max_pose_age = " << nav_opts_.max_pose_age << " s";
    fail(now, ErrorCode::kStalePose, os.str());
    return false;
  }
  return true;
}

void ChaseNavigator::pollTarget(Timestamp now) {
  TimedPoints observations;
  target_.pollObservations(now, observations);
  for (const auto& o : observations) pipeline_->addObservation(o);
}

void ChaseNavigator::updateProgress(Timestamp now) {
  const std::size_t index = std::min(via_offset_ + pipeline_->viaPointIndex(), via_points_.size());
  while (via_reached_ < index) {
    const std::size_t i = via_reached_++;
    pending_.push_back([this, now, i] {
      if (listener_) listener_->onViaPointReached(now, i);
    });
  }
  if (!via_points_.empty() && via_reached_ == via_points_.size() && !completed_at_)
    completed_at_ = now;
  if (!pipeline_->observations().empty()) target_seen_ = true;
  const bool lost =
      target_seen_ ? pipeline_->targetLost(now)
                   : secondsBetween(chase_start_, now) > chase_opts_.pipeline.target_lost_timeout;
  if (lost && !target_lost_) {
    logStr(mrpt::system::LVL_WARN, "target lost\n");
    pending_.push_back([this, now] {
      if (listener_) listener_->onTargetLost(now);
    });
  } else if (!lost && target_lost_) {
    logStr(mrpt::system::LVL_INFO, "target re-acquired\n");
    pending_.push_back([this, now] {
      if (listener_) listener_->onTargetReacquired(now);
    });
  }
  target_lost_ = lost;
}

bool ChaseNavigator::command(Timestamp now, bool plan_changed) {
  if (nav_opts_.command_mode == NavigatorOptions::CommandMode::kSetpoint)
    return vehicle_.sendSetpoint(commanded_.stateAt(now), now);
  return !plan_changed || vehicle_.sendReference(commanded_);
}

void ChaseNavigator::navigationStep() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireInitialized("navigationStep");
  last_report_.reset();
  const Timestamp now = vehicle_.navigationTime();
  try {
    mrpt::poses::CPose3D pose;
    if (state_ == State::kSuspended) {
      // Stopped: keep monitoring the vehicle and buffering observations (for resume()).
      if (readVehicle(now, pose)) {
        obstacles_.pollUpdate(now);  // the next pipeline reads the current field
        pollTarget(now);
        updateProgress(now);
      }
    } else if (state_ == State::kChasing && readVehicle(now, pose)) {
      if (obstacles_.pollUpdate(now)) {
        if (pipeline_->mapChanged(now, obstacles_.collisionField(), obstacles_.visibilityField()))
          logStr(mrpt::system::LVL_INFO, "map updated under the current plan: replanning\n");
      }
      pollTarget(now);
      const ChaserState before = commanded_.stateAt(now);
      StepReport rep = pipeline_->step(now);
      if (rep.replanned && !rep.adopted)
        pending_.push_back([this, now, s = rep.status, m = rep.message] {
          if (listener_) listener_->onReplanFailed(now, s, m);
        });
      if (rep.fallback != StepReport::Fallback::kNone)
        pending_.push_back([this, now, f = rep.fallback, m = rep.message] {
          if (listener_) listener_->onFallbackEngaged(now, f, m);
        });
      const bool changed = rep.adopted || (rep.fallback != StepReport::Fallback::kNone &&
                                           rep.fallback != StepReport::Fallback::kKeepLastPlan);
      if (changed) commanded_ = pipeline_->plan();
      last_report_ = std::move(rep);
      const double tracking =
          (before.position - Eigen::Vector3d(pose.x(), pose.y(), pose.z())).norm();
      if (nav_opts_.max_tracking_error > 0 && tracking > nav_opts_.max_tracking_error) {
        std::ostringstream os;
        os << "vehicle is " << tracking
           << " m from its reference > max_tracking_error = " << nav_opts_.max_tracking_error
           << " m";
        fail(now, ErrorCode::kTrackingError, os.str());
      } else if (!command(now, changed)) {
        fail(now, ErrorCode::kCommandRejected, "the vehicle rejected the reference");
      } else {
        updateProgress(now);
        if (completed_at_ && nav_opts_.finish_delay >= 0 &&
            secondsBetween(*completed_at_, now) >= nav_opts_.finish_delay)
          finish(now, ChaseEndReason::kCompleted);
      }
    }
  } catch (const std::exception& e) {
    fail(now, ErrorCode::kException, e.what());
  }
  dispatchEvents();
}

void ChaseNavigator::brakeToStop(Timestamp now) {
  const ChaserState s = commanded_.stateAt(now);
  commanded_ = s.velocity.norm() > 1e-6
                   ? ReferencePlan::brake(now, s, chase_opts_.pipeline.brake_deceleration)
                   : ReferencePlan::hover(now, s);
  const double clearance = commanded_.minClearance(obstacles_.collisionField(), now,
                                                   chase_opts_.pipeline.clearance_check_dt);
  if (clearance < chase_opts_.pipeline.plan_min_clearance)
    logStr(mrpt::system::LVL_WARN,
           "braking stop keeps only " + std::to_string(clearance) + " m clearance\n");
}

void ChaseNavigator::finish(Timestamp now, ChaseEndReason reason) {
  brakeToStop(now);
  if (!vehicle_.stop(commanded_)) {
    fail(now, ErrorCode::kCommandRejected, "the vehicle rejected stop()");
    return;
  }
  state_ = State::kIdle;
  logStr(mrpt::system::LVL_INFO, std::string("chase ended: ") + toString(reason) + "\n");
  pending_.push_back([this, now, reason] {
    if (listener_) listener_->onChaseEnded(now, reason);
  });
}

void ChaseNavigator::fail(Timestamp now, ErrorCode code, const std::string& message) {
  const bool was_active = state_ == State::kChasing || state_ == State::kSuspended;
  error_ = {code, message};
  state_ = State::kError;
  logStr(mrpt::system::LVL_ERROR, std::string("error (") + toString(code) + "): " + message + "\n");
  if (!vehicle_.emergencyStop()) logStr(mrpt::system::LVL_ERROR, "emergencyStop() failed\n");
  if (was_active)
    pending_.push_back([this, now] {
      if (listener_) listener_->onChaseEnded(now, ChaseEndReason::kError);
    });
}

void ChaseNavigator::cancel() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireInitialized("cancel");
  requireState("cancel", {State::kChasing, State::kSuspended});
  finish(vehicle_.navigationTime(), ChaseEndReason::kCancelled);
  dispatchEvents();
}

void ChaseNavigator::suspend() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireInitialized("suspend");
  requireState("suspend", {State::kChasing});
  const Timestamp now = vehicle_.navigationTime();
  brakeToStop(now);
  if (vehicle_.stop(commanded_)) {
    state_ = State::kSuspended;
    logStr(mrpt::system::LVL_INFO, "chase suspended\n");
  } else {
    fail(now, ErrorCode::kCommandRejected, "the vehicle rejected stop()");
  }
  dispatchEvents();
}

void ChaseNavigator::resume() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireInitialized("resume");
  requireState("resume", {State::kSuspended});
  const Timestamp now = vehicle_.navigationTime();
  mrpt::poses::CPose3D pose;
  if (readVehicle(now, pose)) {
    const std::vector<TimedPoint> history(pipeline_->observations().begin(),
                                          pipeline_->observations().end());
    newPipeline(now, pose, history);
    state_ = State::kChasing;
    logStr(mrpt::system::LVL_INFO, "chase resumed\n");
    if (!command(now, true))
      fail(now, ErrorCode::kCommandRejected, "the vehicle rejected the reference");
  }
  dispatchEvents();
}

void ChaseNavigator::resetError() {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  requireState("resetError", {State::kError});
  state_ = State::kIdle;
  error_ = {};
}

void ChaseNavigator::setForcedReplanFailure(bool on) {
  std::lock_guard<std::recursive_mutex> lock(mutex_);
  forced_failure_ = on;
  if (pipeline_) pipeline_->setForcedReplanFailure(on);
}

void ChaseNavigator::dispatchEvents() {
  std::vector<std::function<void()>> events;
  events.swap(pending_);
  for (auto& e : events) e();
}

}  // namespace cinechaser
