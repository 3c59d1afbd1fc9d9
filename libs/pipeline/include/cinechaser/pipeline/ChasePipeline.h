#pragma once
#include <cinechaser/core/CameraModel.h>
#include <cinechaser/pipeline/PipelineOptions.h>
#include <cinechaser/pipeline/ReferencePlan.h>
#include <cinechaser/pipeline/ReplanStatus.h>
#include <cinechaser/prediction/Prediction.h>
#include <cinechaser/preplanning/Preplanner.h>
#include <cinechaser/smoothing/Smoother.h>
#include <mrpt/system/COutputLogger.h>
#include <mrpt/system/CTimeLogger.h>

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace cinechaser {

struct EscapeSearch;  // the escape fallback's search (pipeline src)

/// All options of the chase, one struct per stage, each with its own INI section.
struct ChaseOptions {
  PipelineOptions pipeline;      ///< [pipeline]
  PredictionOptions prediction;  ///< [prediction]
  PreplanOptions preplanner;     ///< [preplanner]
  SmootherOptions smoother;      ///< [smoother]
  CameraOptions camera;          ///< [camera]: read by every stage and the simulator

  /// Loads every section strictly (unknown keys, bad values: ConfigError).
  void load(const mrpt::config::CConfigFileBase& cfg);
  /// Writes every section with comments.
  void save(mrpt::config::CConfigFileBase& cfg) const;
};

/// What one call to ChasePipeline::step() did.
struct StepReport {
  using Fallback = ReplanFallback;
  bool replanned = false;       ///< a replan was attempted at this step
  bool adopted = false;         ///< the new plan was adopted (all stages succeeded in budget)
  bool new_prediction = false;  ///< a prediction was computed and adopted
  bool recovering = false;  ///< preplanner cost = footage: the last observed aim point is within
                            ///< [pipeline] recovery_margin of an image edge or out of the image,
                            ///< and the replans give the framing priority
  bool recovery_started = false;  ///< the aim point has just come that close to the edge or left
                                  ///< the image (a recovery event: re-prediction and an immediate
                                  ///< replan)
  ReplanStatus status = ReplanStatus::kNotDue;  ///< the outcome of the step
  Fallback fallback = Fallback::kNone;          ///< the fallback engaged instead of a new plan
  std::string message;  ///< the outcome in words: what failed, why, and the fallback (empty when
                        ///< not due or ok)
  std::string detail;   ///< extra diagnostic of the replan (may be empty)
  bool first_corridor_extended =
      false;  ///< box 1 was grown to hold the initial state's control points
  double prediction_ms = 0, preplanning_ms = 0, smoothing_ms = 0, total_ms = 0;
  std::optional<PredictionResult> prediction;  ///< when a prediction ran
  std::optional<PreplanResult> preplan;        ///< when a preplan ran
  std::optional<SmootherResult> smoothing;     ///< when the smoother ran
  std::vector<mrpt::math::TPoint3D>
      aim_points;  ///< predicted aim points at t_1..t_N (when replanned)
};

/// The receding-horizon chase loop (paper Alg. 1): observation buffer, via-point progress,
/// re-prediction on accumulated error or forecast age, and a preplan + smoothing on every
/// replan (at a fixed period and whenever a new prediction arrives). Each replan starts
/// from the state of the current reference at that time, so the executed reference is
/// continuous to acceleration. Failures never throw: they engage a fallback (keep the last
/// plan while it stays clear, else brake to a stop) and are reported (StepReport::status).
/// The options are validated once, in the constructor (ConfigError).
class ChasePipeline {
 public:
  /// `collision` holds phi for clearance (floor included); `visibility` the field for psi
  /// (floor removed; may be the same object). Both must outlive the pipeline.
  /// Throws std::invalid_argument for empty fields or non-finite via-points.
  ChasePipeline(const Esdf& collision, const Esdf& visibility,
                std::vector<mrpt::math::TPoint3D> via_points, ChaseOptions options,
                mrpt::system::COutputLogger* logger = nullptr);

  /// Discards the time logger's statistics (libraries do not print).
  ~ChasePipeline() { timelog_.clear(true); }
  ChasePipeline(const ChasePipeline&) = delete;
  ChasePipeline& operator=(const ChasePipeline&) = delete;

  /// Starts (or restarts) the loop with the chaser hovering at `state`.
  void reset(Timestamp now, const ChaserState& state);
  /// Adds a target observation. Returns false (and counts it) when it is rejected:
  /// non-finite, older than the latest one, or an outlier (see PipelineOptions).
  bool addObservation(const TimedPoint& observation);
  /// Advances the loop to `now`: re-predicts and/or replans when due.
  StepReport step(Timestamp now);
  /// The chaser's reference at time t.
  ChaserState reference(Timestamp t) const { return plan_.stateAt(t); }
  const ReferencePlan& plan() const { return plan_; }
  /// Replaces the collision field (e.g. the map changed); the current plan is re-checked at the
  /// next step.
  void setCollisionField(const Esdf& collision) { collision_ = &collision; }
  /// The field the target's forecast bends around (held by reference; default: the collision
  /// field, whichever is current).
  void setPredictionField(const Esdf& field) { prediction_field_ = &field; }
  /// The map changed (fields replaced, or updated in place): both fields are re-read, and when
  /// the current plan's clearance on the new collision field from `now` on falls below the
  /// preplanner's r_safe, the next step replans at once (the fallbacks cover a failed replan).
  /// Returns true in that case.
  bool mapChanged(Timestamp now, const Esdf& collision, const Esdf& visibility);
  /// Fault injection (simulator, tests): while on, every replan's result is discarded as if it
  /// had passed its time budget, and a fallback is engaged and reported.
  void setForcedReplanFailure(bool on) { forced_failure_ = on; }

  std::size_t viaPointIndex() const { return via_index_; }
  const std::vector<mrpt::math::TPoint3D>& viaPoints() const { return via_points_; }
  const std::deque<TimedPoint>& observations() const { return buffer_; }
  const std::optional<PredictionResult>& prediction() const { return prediction_; }
  std::size_t rejectedObservations() const { return rejected_; }
  bool targetLost(Timestamp now) const;
  const ChaseOptions& options() const { return opts_; }
  mrpt::system::CTimeLogger& timeLogger() { return timelog_; }

 private:
  bool predictionDue(Timestamp now) const;
  void updateFraming(Timestamp now, StepReport& report);
  void fitRecoveryMotion();
  /// Least-squares line through the observations of the last recovery_window seconds (at least
  /// the last three), its speed capped at max_target_speed; false when it cannot be fitted.
  bool fitObservedMotion(Eigen::Vector3d& origin, Eigen::Vector3d& velocity) const;
  /// True when the chaser in `s`, braking its motion relative to the observed target at
  /// [pipeline] recovery_deceleration, would stop where `aim` is outside the camera's
  /// depression window (a target that stops while the chaser closes in).
  bool brakingLeavesWindow(const ChaserState& s, const mrpt::math::TPoint3D& aim) const;
  void runPrediction(Timestamp now, StepReport& report);
  void replan(Timestamp now, StepReport& report);
  bool extendFirstCorridor(SmootherInput& in, double T1, StepReport& report) const;
  void engageFallback(Timestamp now, const ChaserState& state, ReplanStatus status,
                      const std::string& why, StepReport& report);
  bool escapeUnsafeStart(Timestamp now, const ChaserState& state, const std::string& why,
                         StepReport& report);
  bool escapeToView(Timestamp now, const ChaserState& state, const std::string& why,
                    StepReport& report);
  bool escape(Timestamp now, const ChaserState& state, EscapeSearch search, const std::string& why,
              const char* goal, StepReport& report);
  mrpt::math::TPoint3D aimAt(Timestamp t) const;
  void advanceViaPointsAfterJump(const mrpt::math::TPoint3D& from, const mrpt::math::TPoint3D& to);

  const Esdf* collision_;
  const Esdf* visibility_;
  const Esdf* prediction_field_ = nullptr;  // null: collision_
  std::vector<mrpt::math::TPoint3D> via_points_;
  ChaseOptions opts_;
  mrpt::system::COutputLogger* logger_;
  mrpt::system::CTimeLogger timelog_{true, "cinechaser"};

  std::deque<TimedPoint> buffer_;
  std::vector<TimedPoint> outliers_;  // consecutive rejected outliers, for jump detection
  std::size_t rejected_ = 0;
  std::size_t via_index_ = 0;
  std::optional<PredictionResult> prediction_;
  Timestamp prediction_time_{};
  double accumulated_error_ = 0;
  bool force_prediction_ = true;
  ReferencePlan plan_;
  bool have_plan_ = false;  // plan_ came from the smoother
  Timestamp last_replan_{};
  bool replanned_once_ = false;
  bool forced_failure_ = false;
  bool recovering_ = false;    // the last observed aim point is near an image edge or out
  bool force_replan_ = false;  // replan at the next step (a recovery started)
  // While recovering: the observed aim trajectory, recovery_origin_ + recovery_velocity_ * (t -
  // recovery_stamp_) (constant velocity of the last observations), if it could be fitted.
  bool recovery_fit_ = false;
  Timestamp recovery_stamp_{};
  Eigen::Vector3d recovery_origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d recovery_velocity_ = Eigen::Vector3d::Zero();
};

}  // namespace cinechaser
