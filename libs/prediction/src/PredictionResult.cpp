#include <cinechaser/prediction/PredictionResult.h>

namespace cinechaser {

const char* toString(PredictionStatus status) {
  switch (status) {
    case PredictionStatus::kOk:
      return "ok";
    case PredictionStatus::kNotConverged:
      return "not_converged";
    case PredictionStatus::kNoViaPoints:
      return "no_via_points";
    case PredictionStatus::kFinalViaPointReached:
      return "final_via_point_reached";
    case PredictionStatus::kTooFewObservations:
      return "too_few_observations";
    case PredictionStatus::kEqualTimestamps:
      return "equal_timestamps";
    case PredictionStatus::kStationaryTarget:
      return "stationary_target";
    case PredictionStatus::kInvalidViaPoint:
      return "invalid_via_point";
    case PredictionStatus::kViaPointOutsideMap:
      return "via_point_outside_map";
    case PredictionStatus::kViaPointInObstacle:
      return "via_point_in_obstacle";
  }
  return "unknown";
}

const char* toString(PredictionWarningCode code) {
  switch (code) {
    case PredictionWarningCode::kDroppedObservations:
      return "dropped_observations";
    case PredictionWarningCode::kMergedTimestamps:
      return "merged_timestamps";
    case PredictionWarningCode::kObservationInObstacle:
      return "observation_in_obstacle";
    case PredictionWarningCode::kViaPointMoved:
      return "via_point_moved";
  }
  return "unknown";
}

bool PredictionResult::isHold() const {
  return status == PredictionStatus::kFinalViaPointReached ||
         status == PredictionStatus::kTooFewObservations ||
         status == PredictionStatus::kEqualTimestamps ||
         status == PredictionStatus::kStationaryTarget;
}

bool PredictionResult::hasWarning(PredictionWarningCode code) const {
  for (const auto& w : warnings)
    if (w.code == code) return true;
  return false;
}

mrpt::math::TPoint3D PredictionResult::positionAt(Timestamp time) const {
  return trajectory.position(secondsBetween(reference_time, time));
}

}  // namespace cinechaser
