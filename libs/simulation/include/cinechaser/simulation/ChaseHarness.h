#pragma once
// What simulate() and replay() share: the chaser's start, the recording of each replan and
// the sampling of the executed chase. Both drive a SimulatedVehicle through a ChaseNavigator.
#include <cinechaser/core/CameraModel.h>
#include <cinechaser/core/Options.h>
#include <cinechaser/pipeline/ChaseNavigator.h>
#include <cinechaser/simulation/RunRecord.h>

#include <cmath>
#include <functional>
#include <string>

namespace cinechaser {

struct Scenario;

/// Called during a run with the run time and its total [s].
using ProgressCallback = std::function<void(double t, double total)>;

/// Options of the run harness, read from the run's own section ([simulation] or [playback]).
struct HarnessOptions {
  double dt = 0.05;             ///< [s] navigation step (= spacing of the recorded samples)
  double plan_sample_dt = 0.2;  ///< [s] sampling of each replan's planned path in the run record
  std::string chaser_start =
      "behind";                 ///< behind: behind the target at start_distance; or "x y z" [m]
  double start_distance = 0.0;  ///< [m] start distance behind the target (0: preplanner d_des)
  double start_elevation =
      30.0 * M_PI / 180;        ///< [rad] elevation of the start above the aim point (INI: degrees)
  bool progress = true;         ///< print a progress line (apps only)
  double max_duration = 14400;  ///< [s] most simulated time one run may cover (a bound, not a
                                ///< stop: a longer run is refused before it starts)

  /// Reads, writes (with comments) and checks these keys inside section `s` of a larger struct.
  void load(const mrpt::config::CConfigFileBase& c, const std::string& s);
  void save(mrpt::config::CConfigFileBase& c, const std::string& s) const;
  void validate(const std::string& s) const;
  /// Throws ConfigError "[section] max_duration = …" (naming what asked for it: `what`) when a
  /// run of `duration` seconds would exceed max_duration or take more than 10^8 steps of dt.
  void requireDuration(double duration, const std::string& section, const std::string& what) const;
};

/// The chaser's start: the given point, or (behind) `start_distance` behind the target's first
/// metre of travel at `start_elevation` above its aim point, turned around the target until
/// the spot is clear by r_safe and sees the aim point.
mrpt::math::TPoint3D chaserStart(const Scenario& scenario, const HarnessOptions& options);

/// Appends the navigator's last step to `rec.replans` when it replanned or engaged a fallback.
/// `t` [s] is the run time of the step at `now`; the plan is sampled every `plan_sample_dt`
/// over the prediction horizon.
void recordStep(const ChaseNavigator& navigator, double t, Timestamp now, double plan_sample_dt,
                RunRecord& rec);

/// One sample of the executed chase: psi on the visibility field, phi on the collision field,
/// the camera's field of view, for the target at `target` (aim point `target_height` above).
RunSample sampleChase(double t, const mrpt::math::TPoint3D& target, double target_height,
                      const ChaserState& chaser, const Esdf& collision, const Esdf& visibility,
                      const CameraOptions& camera, bool observed);

}  // namespace cinechaser
