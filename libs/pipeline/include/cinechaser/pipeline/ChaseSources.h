#pragma once
#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/world/Esdf.h>

#include <deque>

namespace cinechaser {

/// Where target observations come from: polled at every ChaseNavigator::navigationStep().
class TargetSource {
 public:
  virtual ~TargetSource() = default;
  /// Appends the observations that arrived since the last call (oldest first) to `out`.
  virtual void pollObservations(Timestamp now, TimedPoints& out) = 0;
};

/// A TargetSource fed by the user (e.g. from a detector callback): push(), then the
/// navigator drains it at its next step.
class ObservationQueue : public TargetSource {
 public:
  void push(const TimedPoint& observation) { queue_.push_back(observation); }
  void pollObservations(Timestamp now, TimedPoints& out) override;
  std::size_t size() const { return queue_.size(); }

 private:
  std::deque<TimedPoint> queue_;
};

/// Where the obstacle map comes from. The fields returned must stay alive (and unchanged)
/// until the next pollUpdate() that returns true, or the end of the chase.
class ObstacleSource {
 public:
  virtual ~ObstacleSource() = default;
  /// phi for clearance (floor included).
  virtual const Esdf& collisionField() const = 0;
  /// phi for visibility psi (floor removed; may be the collision field).
  virtual const Esdf& visibilityField() const = 0;
  /// phi of the obstacles the target's forecast bends around (the collision field unless a
  /// source says otherwise: with an online map, only the obstacles seen so far; the target
  /// walks through space the drone has not seen yet).
  virtual const Esdf& predictionField() const { return collisionField(); }
  /// Polled at every step; returns true when a field changed since the last call (both are then
  /// read again).
  virtual bool pollUpdate(Timestamp now) {
    (void)now;
    return false;
  }
};

/// An ObstacleSource over two fields that never change (held by reference).
class FixedObstacles : public ObstacleSource {
 public:
  FixedObstacles(const Esdf& collision, const Esdf& visibility)
      : collision_(collision), visibility_(visibility) {}
  const Esdf& collisionField() const override { return collision_; }
  const Esdf& visibilityField() const override { return visibility_; }

 private:
  const Esdf& collision_;
  const Esdf& visibility_;
};

}  // namespace cinechaser
