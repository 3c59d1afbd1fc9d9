#pragma once
#include <cinechaser/pipeline/ChaseEventListener.h>
#include <cinechaser/pipeline/ChasePipeline.h>
#include <cinechaser/pipeline/ChaseSources.h>
#include <cinechaser/pipeline/ChaseVehicle.h>
#include <cinechaser/pipeline/NavigatorOptions.h>
#include <mrpt/system/COutputLogger.h>

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cinechaser {

/// Thrown by a ChaseNavigator command that is illegal in the current state (the state is
/// unchanged).
class IllegalTransition : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// A 3D chase navigator in the style of mrpt::nav::CAbstractNavigator / CWaypointsNavigator,
/// wrapping ChasePipeline (paper Alg. 1). The user provides a ChaseVehicle, a TargetSource
/// and an ObstacleSource, then calls initialize(), startChase(via_points) and
/// navigationStep() periodically.
///
/// States and transitions (any other command throws IllegalTransition, state unchanged):
///   IDLE      --startChase()--> CHASING        CHASING   --suspend()-->     SUSPENDED
///   CHASING   --cancel()-->     IDLE           SUSPENDED --resume()-->      CHASING
///   SUSPENDED --cancel()-->     IDLE           ERROR     --resetError()-->  IDLE
///   CHASING   --final via-point + finish_delay (navigationStep)--> IDLE
///   CHASING, SUSPENDED --vehicle/command failure (navigationStep)--> ERROR
/// cancel(), suspend() and the end of a chase send the vehicle a braking stop; ERROR calls
/// its emergencyStop(). initialize() is legal in IDLE only; every other command needs it.
class ChaseNavigator : public mrpt::system::COutputLogger {
 public:
  enum class State { kIdle, kChasing, kSuspended, kError };
  enum class ErrorCode {
    kNone,
    kVehicleState,     ///< getCurrentPoseAndTwist() failed
    kStalePose,        ///< the vehicle pose is older than max_pose_age
    kTrackingError,    ///< the vehicle is farther than max_tracking_error from its reference
    kCommandRejected,  ///< sendReference() / sendSetpoint() / stop() returned false
    kException,        ///< a stage or a source threw
  };
  struct ErrorReason {
    ErrorCode code = ErrorCode::kNone;
    std::string message;  ///< human-readable, with the values involved
  };

  /// The three interfaces must outlive the navigator. Logging goes through this
  /// COutputLogger (console output off by default: libraries do not print).
  ChaseNavigator(ChaseVehicle& vehicle, ObstacleSource& obstacles, TargetSource& target);
  ~ChaseNavigator() override;
  ChaseNavigator(const ChaseNavigator&) = delete;
  ChaseNavigator& operator=(const ChaseNavigator&) = delete;

  /// Loads [pipeline] [prediction] [preplanner] [smoother] [navigator] strictly (ConfigError). IDLE
  /// only.
  void loadConfigFile(const mrpt::config::CConfigFileBase& cfg);
  /// Writes every section with comments.
  void saveConfigFile(mrpt::config::CConfigFileBase& cfg) const;
  /// Sets the options directly (validated: ConfigError). IDLE only.
  void setOptions(const ChaseOptions& chase, const NavigatorOptions& navigator);
  /// Listener of the navigation events (nullptr: none); it must outlive the navigator.
  void setEventListener(ChaseEventListener* listener);

  /// Checks the options and the obstacle fields (std::invalid_argument when empty). IDLE only.
  void initialize();
  /// Starts a chase of the target through `via_points` from the vehicle's current pose
  /// (the reference starts at rest there, yaw = the pose's yaw). IDLE only. Returns false
  /// (state ERROR) when the vehicle state cannot be read or the first command is rejected.
  bool startChase(const std::vector<mrpt::math::TPoint3D>& via_points);
  /// One cycle: read the vehicle, poll the sources, run the pipeline, command the vehicle,
  /// emit events. Call it periodically in any state (after initialize()).
  void navigationStep();
  /// CHASING or SUSPENDED -> IDLE; brakes the vehicle to a stop.
  void cancel();
  /// CHASING -> SUSPENDED; brakes the vehicle to a stop. Observations keep being buffered.
  void suspend();
  /// SUSPENDED -> CHASING; replans from the vehicle's current pose, keeping the via-point
  /// progress and the observation buffer.
  void resume();
  /// ERROR -> IDLE.
  void resetError();
  /// Fault injection (simulator, tests): while on, every replan is discarded as over its time
  /// budget (ChasePipeline::setForcedReplanFailure); kept for pipelines built later.
  void setForcedReplanFailure(bool on);

  State state() const { return state_; }
  const ErrorReason& errorReason() const { return error_; }
  bool initialized() const { return initialized_; }
  /// The reference last commanded to the vehicle (plan, braking stop or hover) at time t.
  ChaserState reference(Timestamp t) const { return commanded_.stateAt(t); }
  const ReferencePlan& commandedPlan() const { return commanded_; }
  /// The pipeline's report of the last navigationStep() (empty when the pipeline did not step).
  const std::optional<StepReport>& lastStepReport() const { return last_report_; }
  /// [-] via-points the target has reached (0 .. via_points.size()).
  std::size_t viaPointsReached() const { return via_reached_; }
  const std::vector<mrpt::math::TPoint3D>& viaPoints() const { return via_points_; }
  bool targetLost() const { return target_lost_; }
  const ChaseOptions& chaseOptions() const { return chase_opts_; }
  const NavigatorOptions& navigatorOptions() const { return nav_opts_; }
  /// The current pipeline (nullptr before the first chase).
  const ChasePipeline* pipeline() const { return pipeline_.get(); }

 private:
  void requireState(const char* command, std::initializer_list<State> legal) const;
  void requireInitialized(const char* command) const;
  void newPipeline(Timestamp now, const mrpt::poses::CPose3D& pose,
                   const std::vector<TimedPoint>& history);
  bool readVehicle(Timestamp now, mrpt::poses::CPose3D& pose);
  void pollTarget(Timestamp now);
  void updateProgress(Timestamp now);
  bool command(Timestamp now, bool plan_changed);
  void brakeToStop(Timestamp now);
  void fail(Timestamp now, ErrorCode code, const std::string& message);
  void finish(Timestamp now, ChaseEndReason reason);
  void dispatchEvents();

  ChaseVehicle& vehicle_;
  ObstacleSource& obstacles_;
  TargetSource& target_;
  ChaseEventListener* listener_ = nullptr;
  ChaseOptions chase_opts_;
  NavigatorOptions nav_opts_;
  std::recursive_mutex mutex_;

  bool initialized_ = false;
  State state_ = State::kIdle;
  ErrorReason error_;
  std::unique_ptr<ChasePipeline> pipeline_;
  std::vector<mrpt::math::TPoint3D> via_points_;
  std::size_t via_offset_ = 0;  // via-points reached before the current pipeline was built
  std::size_t via_reached_ = 0;
  std::optional<Timestamp> completed_at_;  // when the final via-point was reached
  Timestamp chase_start_{};
  bool target_seen_ = false;
  bool target_lost_ = false;
  ReferencePlan commanded_;
  std::optional<StepReport> last_report_;
  std::vector<std::function<void()>> pending_;
  bool forced_failure_ = false;
};

const char* toString(ChaseNavigator::State s);
const char* toString(ChaseNavigator::ErrorCode e);

}  // namespace cinechaser
