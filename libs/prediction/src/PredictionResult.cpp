#include <cinechaser/prediction/PredictionResult.h>

namespace cinechaser {

const char* toString(PredictionStatus status) {
  switch (status) {
    case PredictionStatus::kOk: return "kOk";
    case PredictionStatus::kNotConverged: return "kNotConverged";
    case PredictionStatus::kNoViaPoints: return "kNoViaPoints";
    case PredictionStatus::kFinalViaPointReached: return "kFinalViaPointReached";
    case PredictionStatus::kTooFewObservations: return "kTooFewObservations";
    case PredictionStatus::kEqualTimestamps: return "kEqualTimestamps";
    case PredictionStatus::kStationaryTarget: return "kStationaryTarget";
    case PredictionStatus::kInvalidObservation: return "kInvalidObservation";
    case PredictionStatus::kInvalidViaPoint: return "kInvalidViaPoint";
    case PredictionStatus::kViaPointOutsideMap: return "kViaPointOutsideMap";
    case PredictionStatus::kViaPointInObstacle: return "kViaPointInObstacle";
    case PredictionStatus::kObservationInObstacle: return "kObservationInObstacle";
  }
  return "unknown";
}

bool isHold(PredictionStatus status) {
  return status == PredictionStatus::kFinalViaPointReached ||
         status == PredictionStatus::kTooFewObservations ||
         status == PredictionStatus::kEqualTimestamps || status == PredictionStatus::kStationaryTarget;
}

mrpt::math::TPoint3D PredictionResult::positionAt(Timestamp time) const {
  return trajectory.position(secondsBetween(reference_time, time));
}

}  // namespace cinechaser
