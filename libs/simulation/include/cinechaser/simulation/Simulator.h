#pragma once
#include <cinechaser/pipeline/ChaseEventListener.h>
#include <cinechaser/simulation/ChaseHarness.h>
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/simulation/Scenario.h>

#include <functional>

namespace cinechaser {

/// Injected faults, for reliability tests (none by default).
struct SimulationFaults {
  /// Observations in [t0, t1) are dropped (target unobserved).
  std::vector<std::pair<double, double>> dropouts;
  /// At time t an observation is displaced by offset (a single outlier).
  std::vector<std::pair<double, mrpt::math::TPoint3D>> outliers;
  /// Observations in [t0, t1) are NaN.
  std::vector<std::pair<double, double>> nan_observations;
  /// Replans in [t0, t1) fail: their results are discarded as over the time budget.
  std::vector<std::pair<double, double>> stage_failures;
  /// At time t the collision field is replaced by this one (the map changed).
  double map_change_time = -1;
  std::shared_ptr<const Esdf> changed_collision;
  /// Receives the navigator's events (target lost, replan failed, fallback...); may be null.
  ChaseEventListener* listener = nullptr;
};

/// Runs the closed-loop chase of a scenario: the target moves, is observed at the set rate
/// (noise, dropouts, fixed seed), the pipeline plans, the chaser tracks its reference, and
/// every step is recorded (psi on the visibility field, phi on the collision field, FOV).
RunRecord simulate(const Scenario& scenario, const ProgressCallback& progress = {},
                   const SimulationFaults& faults = {});

/// The chaser's start position for the scenario ([simulation]'s chaser_start, see chaserStart).
mrpt::math::TPoint3D chaserStart(const Scenario& scenario);

}  // namespace cinechaser
