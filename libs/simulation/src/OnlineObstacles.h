#pragma once
// [mapping] mode = online in the simulator and in playback: the planner's map built from the
// drone's simulated depth sensor, and the cost of each control cycle that had a scan.
#include <cinechaser/pipeline/ChaseNavigator.h>
#include <cinechaser/pipeline/SimulatedVehicle.h>
#include <cinechaser/simulation/ChaseHarness.h>
#include <cinechaser/simulation/DepthSensor.h>
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/world/OnlineMap.h>

namespace cinechaser {

/// The planner's fields are the online map's, fed at [mapping] rate by the drone's depth sensor
/// (rays cast on the true collision grid `sc.collision_grid`) from the drone's pose; each scan
/// goes into `rec.scans`.
class OnlineObstacles : public ObstacleSource {
 public:
  /// `sc`, `drone` and `rec` must outlive this; `chaser_start` is the centre of the start bubble.
  OnlineObstacles(const Scenario& sc, const SimulatedVehicle& drone, Timestamp start,
                  RunRecord& rec, const mrpt::math::TPoint3D& chaser_start);

  const Esdf& collisionField() const override { return map_.collisionField(); }
  const Esdf& visibilityField() const override { return map_.visibilityField(); }
  const Esdf& predictionField() const override { return map_.obstacleField(); }
  bool pollUpdate(Timestamp now) override;

  /// Runs one navigation step of `navigator` (whose obstacle source is this); with look =
  /// forecast its pipeline's current forecast aims every other scan taken during it, unless
  /// the last replan failed (then all look as travel until one succeeds). When a scan came
  /// in during it, that scan gets the step's cost, wall and thread CPU: map update + replan
  /// (and the rest of the step), the simulated sensor's ray casting excluded.
  void navigationStep(ChaseNavigator& navigator);

  /// Puts the map's final cell states and the share of the flight envelope (of the target's
  /// path, with `harness`'s chaser start) known into `rec`.
  void finish(const HarnessOptions& harness);

 private:
  const Scenario& sc_;
  const SimulatedVehicle& drone_;
  Timestamp start_;
  RunRecord& rec_;
  OnlineMap map_;
  DepthSensor sensor_;
  double next_scan_ = 0;
  const ChaseNavigator* navigator_ = nullptr;  // the last navigationStep's: its forecast aims
                                               // the sensor (look = forecast)
  bool replan_failed_ = false;  // the last replan found no plan: the sensor looks as travel
  double sense_ms_ = 0, sense_cpu_ms_ = 0;  // [ms] the last scan's ray casting
};

}  // namespace cinechaser
