#pragma once
// What a chase run (simulation or rawlog playback) records, and the metrics computed from it.
#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/core/TimedPoint.h>
#include <cinechaser/pipeline/ReplanStatus.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/math/TPoint3D.h>

#include <memory>
#include <string>
#include <vector>

namespace cinechaser {

/// One sample of the executed chase, at the simulator/playback step.
struct RunSample {
  double t = 0;                          ///< [s] since the run start
  mrpt::math::TPoint3D target{0, 0, 0};  ///< [m] true target position (as recorded/simulated)
  mrpt::math::TPoint3D aim{0, 0, 0};     ///< [m] point the camera aims at (target + target_height)
  mrpt::math::TPoint3D chaser{0, 0, 0};  ///< [m] drone position
  double yaw = 0;                        ///< [rad] drone (camera) yaw
  double pitch = 0;                      ///< [rad] camera pitch down (fixed or gimbal)
  double framing_error = 0;         ///< [rad] angle between the aim ray and the desired image ray
  double psi = 0;                   ///< [m] visibility psi(chaser; aim), visibility field
  double phi_chaser = 0;            ///< [m] phi(chaser), collision field
  double phi_target = 0;            ///< [m] phi(aim), visibility field
  bool line_of_sight_free = false;  ///< psi > 0: no occupied voxel on the line of sight
  bool in_fov = false;              ///< aim point inside the camera's field of view
  bool observed = false;            ///< an observation of the target was produced at this step
};

/// One replan of the receding-horizon loop, or a fallback engaged between replans (the kept
/// plan stopped being clear): `replanned` tells which.
struct ReplanRecord {
  double t = 0;           ///< [s] since the run start
  bool replanned = true;  ///< a replan ran at this step (false: only a fallback was engaged)
  ReplanStatus status = ReplanStatus::kNotDue;  ///< the pipeline's outcome of the step
  std::string message;                          ///< the outcome in words (StepReport::message)
  bool ok = false;  ///< all stages succeeded and the new plan was adopted
  ReplanFallback fallback = ReplanFallback::kNone;  ///< the fallback engaged (kNone: none)
  bool new_prediction = false;                      ///< prediction was (re)computed at this replan
  bool recovering = false;        ///< the aim point was near an image edge or out of the image
                                  ///< (StepReport::recovering)
  bool recovery_started = false;  ///< a recovery event began at this step
  double prediction_ms = 0, preplanning_ms = 0, smoothing_ms = 0, total_ms = 0;
  bool preplan_budget_limited = false;  ///< the preplanner's budget stopped its search
  double preplan_gap = 0;  ///< [-] its proven optimality gap (cost - lower bound; 0: exact)
  double preplan_relative_gap = 0;                     ///< [-] preplan_gap / cost
  std::vector<mrpt::math::TPoint3D> planned;           ///< sampled planned chaser path
  std::vector<mrpt::math::TPoint3D> viewpoints;        ///< preplanner viewpoints v_1..v_N
  std::vector<mrpt::math::TPoint3D> predicted_target;  ///< predicted aim points over the horizon
  std::vector<OrientedBox> corridors;  ///< the preplanner's corridor boxes (when it ran)
};

/// One scan of the drone's depth sensor and the online map's update from it ([mapping] mode =
/// online).
struct ScanRecord {
  double t = 0;                              ///< [s] since the run start
  mrpt::math::TPoint3D origin{0, 0, 0};      ///< [m] the sensor's position
  double yaw = 0;                            ///< [rad] the sensor's yaw
  double pitch_down = 0;                     ///< [rad] the sensor's pitch below the horizon
  std::vector<mrpt::math::TPoint3D> points;  ///< [m] the returns, sensor frame (x ahead, z up)
  std::size_t rays = 0;                      ///< rays cast
  std::size_t changed_cells = 0;  ///< cells of the collision or visibility grid that changed
  double insert_ms = 0;           ///< [ms] OctoMap ray casting
  double fields_ms = 0;           ///< [ms] the grids and their incremental fields
  double update_ms = 0;           ///< [ms] insert_ms + fields_ms
  double update_cpu_ms = 0;       ///< [ms] the same, thread CPU time
  /// [ms] the control cycle the scan came in: map update + replan (when one ran) and the rest of
  /// the navigation step, the simulated sensor's ray casting excluded; wall time.
  double cycle_ms = 0;
  double cycle_cpu_ms = 0;  ///< [ms] the same, thread CPU time (the cost on one core)
};

/// Everything a run produced, in run-relative seconds.
struct RunRecord {
  std::string name;                              ///< scenario name
  Timestamp start{};                             ///< wall/simulated timestamp of t = 0
  std::vector<mrpt::math::TPoint3D> via_points;  ///< target via-points G
  std::vector<TimedPoint> observations;          ///< observations fed to the pipeline
  std::vector<RunSample> samples;                ///< executed chase, equally spaced in t
  std::vector<ReplanRecord> replans;
  std::vector<ScanRecord> scans;  ///< the depth scans ([mapping] mode = online; else none)
  /// mode = online: the online map's cell states at the end (kFree, kOccupied, kUnknown).
  std::shared_ptr<const OccupancyGrid> online_map;
  double envelope_seen_fraction = 0;  ///< mode = online: share of the flight envelope's cells
                                      ///< known at the end (seen, or from the prior)
  std::vector<std::string> warnings;  ///< found before the run; each makes the verdict degraded
};

/// Median / 95th / 99th percentile / maximum of a series (linear interpolation between ranks).
struct TimingStats {
  double median = 0, p95 = 0, p99 = 0, max = 0;
};
TimingStats timingStats(std::vector<double> values);

/// The metrics of a run (keys of metrics.json).
struct RunMetrics {
  double target_mean_speed_mps = 0;     ///< [m/s] mean speed of the true target
  double mean_visibility_m = 0;         ///< [m] mean psi(x_c; x_p) over samples
  double occlusion_duration_s = 0;      ///< [s] time with the line of sight blocked (psi <= 0)
  double out_of_fov_duration_s = 0;     ///< [s] time with the aim point outside the FOV
  double flight_distance_m = 0;         ///< [m] chaser path length
  double target_path_m = 0;             ///< [m] true target path length
  double min_clearance_m = 0;           ///< [m] min phi(x_c)
  int collisions = 0;                   ///< contiguous episodes with phi(x_c) <= 0
  double mean_tracking_distance_m = 0;  ///< [m] mean |x_c - aim|
  int replans = 0;          ///< replans that ran (fallbacks between replans are not replans)
  int replan_failures = 0;  ///< replans whose new plan was not adopted
  int fallbacks = 0;        ///< fallbacks engaged, at a replan or between replans
  TimingStats timing_prediction_ms, timing_preplanning_ms, timing_smoothing_ms, timing_total_ms;
  int preplans_budget_limited = 0;      ///< replans whose preplan the budget stopped (proven gap)
  double preplan_relative_gap_max = 0;  ///< [-] the largest proven relative gap of those
  double sim_duration_s = 0;            ///< [s] duration covered by the samples
  // Footage (the camera operator's view).
  double in_frame_fraction = 0;       ///< [-] share of the time with the aim point in the image
  double max_out_of_frame_s = 0;      ///< [s] longest contiguous time with the aim point out of it
  double framing_error_mean_deg = 0;  ///< [deg] mean angle between aim ray and desired image ray
  double framing_error_p95_deg = 0;   ///< [deg] its 95th percentile over the samples
  double view_rate_mean_dps = 0;      ///< [deg/s] mean angular rate of the optical axis direction
  double view_rate_p95_dps = 0;       ///< [deg/s] its 95th percentile
  double camera_jerk_mean = 0;        ///< [m/s^3] mean |third derivative| of the camera position
  double camera_jerk_p95 = 0;         ///< [m/s^3] its 95th percentile
  int loops_around_target = 0;        ///< full turns of the chaser's bearing around the target
  int side_switches = 0;    ///< changes of the side (left/right of the target's heading) the
                            ///< chaser films from
  int recovery_events = 0;  ///< times the pipeline found the observed aim point at the image
                            ///< edge ([pipeline] recovery_margin) or out of the image
  // Online mapping ([mapping] mode = online; 0 without scans).
  int map_scans = 0;                     ///< depth scans inserted into the online map
  TimingStats timing_map_update_ms;      ///< [ms] OctoMap insert + incremental fields, per scan
  TimingStats timing_map_update_cpu_ms;  ///< [ms] the same, thread CPU time
  /// [ms] per control cycle that had a scan: map update + replan (ScanRecord::cycle_ms)
  TimingStats timing_map_cycle_ms;
  TimingStats timing_map_cycle_cpu_ms;  ///< [ms] the same, thread CPU time (one core)
  double envelope_seen_fraction = 0;    ///< [-] share of the flight envelope's cells known at the
                                        ///< end of the run (seen, or from the prior)
};

/// Computes the metrics; each sample stands for the interval until the next one (the last one
/// for the spacing before it). Timings are over the replans that ran. Rates and jerk are finite
/// differences of consecutive samples. A loop is a change of 360 deg of the chaser's bearing
/// around the target since the last loop; the side is left (right) while the chaser's bearing
/// from the target is 30..150 deg left (right) of the target's heading (a moving target,
/// >= 0.1 m/s over a sample), and kept in between.
RunMetrics computeMetrics(const RunRecord& run);

}  // namespace cinechaser
