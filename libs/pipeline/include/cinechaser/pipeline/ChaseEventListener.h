#pragma once
#include <cinechaser/core/Time.h>
#include <cinechaser/pipeline/ChasePipeline.h>

#include <cstddef>
#include <string>

namespace cinechaser {

/// Why a chase ended.
enum class ChaseEndReason { kCompleted, kCancelled, kError };
const char* toString(ChaseEndReason r);

/// Navigation events of ChaseNavigator (the counterpart of CRobot2NavInterface's
/// send*Event callbacks). Events are queued while the navigator works and dispatched at
/// the end of the public call that produced them, in the order they happened, so a
/// handler may call the navigator (e.g. cancel() on onTargetLost). Default: ignore.
class ChaseEventListener {
 public:
  virtual ~ChaseEventListener() = default;
  /// startChase() succeeded (resume() emits no event).
  virtual void onChaseStarted(Timestamp t) { (void)t; }
  /// The chase ended (state IDLE after kCompleted/kCancelled, ERROR after kError).
  virtual void onChaseEnded(Timestamp t, ChaseEndReason reason) {
    (void)t;
    (void)reason;
  }
  /// The target reached via-point `index` (0-based, of the list given to startChase()).
  virtual void onViaPointReached(Timestamp t, std::size_t index) {
    (void)t;
    (void)index;
  }
  /// No observation for [pipeline] target_lost_timeout.
  virtual void onTargetLost(Timestamp t) { (void)t; }
  /// An observation arrived after onTargetLost.
  virtual void onTargetReacquired(Timestamp t) { (void)t; }
  /// A replan was attempted and not adopted; `status` says what failed, `message` why.
  virtual void onReplanFailed(Timestamp t, ReplanStatus status, const std::string& message) {
    (void)t;
    (void)status;
    (void)message;
  }
  /// The pipeline engaged a fallback (keep last plan, brake, hover, escape); `message` says why.
  virtual void onFallbackEngaged(Timestamp t, StepReport::Fallback fallback,
                                 const std::string& message) {
    (void)t;
    (void)fallback;
    (void)message;
  }
};

}  // namespace cinechaser
