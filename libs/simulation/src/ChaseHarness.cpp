#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/simulation/ChaseHarness.h>
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/world/Visibility.h>

#include <cmath>
#include <sstream>

namespace cinechaser {

void HarnessOptions::load(const mrpt::config::CConfigFileBase& c, const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(dt, double, c, s);
  MRPT_LOAD_CONFIG_VAR(plan_sample_dt, double, c, s);
  chaser_start = c.read_string(s, "chaser_start", chaser_start);
  MRPT_LOAD_CONFIG_VAR(start_distance, double, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(start_elevation, c, s);
  MRPT_LOAD_CONFIG_VAR(progress, bool, c, s);
  MRPT_LOAD_CONFIG_VAR(max_duration, double, c, s);
}

void HarnessOptions::save(mrpt::config::CConfigFileBase& c, const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(dt, "[s] navigation step (= spacing of the recorded samples)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(plan_sample_dt, "[s] sampling of each replan's path in the record");
  MRPT_SAVE_CONFIG_VAR_COMMENT(chaser_start, "behind | x y z");
  MRPT_SAVE_CONFIG_VAR_COMMENT(start_distance,
                               "[m] start distance behind the target (0: preplanner d_des)");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("start_elevation", start_elevation,
                                       "[deg] start elevation above the aim point");
  MRPT_SAVE_CONFIG_VAR_COMMENT(progress, "print a progress line");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_duration, "[s] most simulated time one run may cover");
}

void HarnessOptions::validate(const std::string& s) const {
  requireOption(dt > 0 && dt <= 1, s, "dt", dt, "must be in (0, 1] s");
  // Every replan's path is kept in the run record at this step: bounded below.
  requireOption(plan_sample_dt >= 0.01 && plan_sample_dt <= 10, s, "plan_sample_dt", plan_sample_dt,
                "must be in [0.01, 10] s");
  requireOption(start_distance >= 0, s, "start_distance", start_distance, "must be >= 0");
  requireOption(std::abs(start_elevation) < M_PI / 2, s, "start_elevation",
                start_elevation * 180 / M_PI, "must be within (-90, 90) degrees");
  if (chaser_start != "behind") parsePointList(chaser_start, s, "chaser_start");
  requireOption(std::isfinite(max_duration) && max_duration > 0, s, "max_duration", max_duration,
                "must be finite and > 0");
}

void HarnessOptions::requireDuration(double duration, const std::string& section,
                                     const std::string& what) const {
  constexpr double kMaxSteps = 1e8;
  std::ostringstream os;
  if (!(std::isfinite(duration) && duration <= max_duration)) {
    os << "[" << section << "] max_duration = " << max_duration << ": the run would simulate "
       << duration << " s (" << what << "); raise max_duration or shorten the run";
    throw ConfigError(os.str());
  }
  if (duration / dt > kMaxSteps) {
    os << "[" << section << "] dt = " << dt << ": the run of " << duration << " s (" << what
       << ") would take " << duration / dt << " steps, more than " << kMaxSteps;
    throw ConfigError(os.str());
  }
}

mrpt::math::TPoint3D chaserStart(const Scenario& sc, const HarnessOptions& so) {
  if (so.chaser_start != "behind")
    return parsePointList(so.chaser_start, "simulation", "chaser_start").at(0);
  auto aim = sc.target.position(sc.target.startTime());
  aim.z += sc.chase.pipeline.target_height;
  // Heading of the target over its first metre of travel.
  Eigen::Vector3d dir(1, 0, 0);
  for (double t = sc.target.startTime(); t <= sc.target.endTime(); t += 0.1) {
    const Eigen::Vector3d d =
        toEigen(sc.target.position(t)) - toEigen(sc.target.position(sc.target.startTime()));
    if (Eigen::Vector2d(d.x(), d.y()).norm() > 1.0) {
      dir = Eigen::Vector3d(d.x(), d.y(), 0).normalized();
      break;
    }
  }
  const double dist = so.start_distance > 0 ? so.start_distance : sc.chase.preplanner.d_des;
  const double r_safe = sc.chase.preplanner.r_safe;
  auto around = [&](double a) {
    return mrpt::math::TPoint3D{aim.x + dist * std::cos(so.start_elevation) * std::cos(a),
                                aim.y + dist * std::cos(so.start_elevation) * std::sin(a),
                                aim.z + dist * std::sin(so.start_elevation)};
  };
  // Behind the target; if that spot is not clear and visible, turn around the target.
  const double base = std::atan2(-dir.y(), -dir.x());
  for (int i = 0; i < 72; ++i) {
    const mrpt::math::TPoint3D p = around(base + (i % 2 ? 1 : -1) * ((i + 1) / 2) * (M_PI / 36));
    if (sc.collision->contains(p) && sc.collision->distance(p) >= r_safe &&
        visibility(*sc.visibility, p, aim) > 0)
      return p;
  }
  return around(base);
}

void recordStep(const ChaseNavigator& navigator, double t, Timestamp now, double plan_sample_dt,
                RunRecord& rec) {
  const auto& rep = navigator.lastStepReport();
  if (!rep || (!rep->replanned && rep->fallback == StepReport::Fallback::kNone)) return;
  ReplanRecord r;
  r.t = t;
  r.status = rep->status;
  r.message = rep->message;
  r.replanned = rep->replanned;
  r.ok = rep->adopted;
  r.fallback = rep->fallback;
  r.new_prediction = rep->new_prediction;
  r.recovering = rep->recovering;
  r.recovery_started = rep->recovery_started;
  r.prediction_ms = rep->prediction_ms;
  r.preplanning_ms = rep->preplanning_ms;
  r.smoothing_ms = rep->smoothing_ms;
  r.total_ms = rep->total_ms;
  const double horizon = navigator.chaseOptions().prediction.horizon;
  for (double s = 0; s <= horizon + 1e-9; s += plan_sample_dt)
    r.planned.push_back(toTPoint(navigator.reference(addSeconds(now, s)).position));
  if (rep->preplan) {
    r.preplan_budget_limited = rep->preplan->budget_limited;
    r.preplan_gap = rep->preplan->gap();
    r.preplan_relative_gap = rep->preplan->relativeGap();
    r.viewpoints = rep->preplan->viewpoints;
    r.corridors = rep->preplan->corridors;
  }
  r.predicted_target = rep->aim_points;
  rec.replans.push_back(std::move(r));
}

RunSample sampleChase(double t, const mrpt::math::TPoint3D& target, double target_height,
                      const ChaserState& chaser, const Esdf& collision,
                      const Esdf& visibility_field, const CameraOptions& camera, bool observed) {
  RunSample smp;
  smp.t = t;
  smp.target = target;
  smp.aim = target;
  smp.aim.z += target_height;
  smp.chaser = toTPoint(chaser.position);
  smp.yaw = chaser.yaw;
  smp.psi = visibility(visibility_field, smp.chaser, smp.aim);
  smp.phi_chaser = collision.distance(smp.chaser);
  smp.phi_target = visibility_field.distance(smp.aim);
  smp.line_of_sight_free = smp.psi > 0;
  smp.pitch = camera.pitchOf(chaser.pitch);
  smp.in_fov = inFieldOfView(camera, smp.chaser, smp.yaw, smp.pitch, smp.aim);
  smp.framing_error = framingError(camera, smp.chaser, smp.yaw, smp.pitch, smp.aim);
  smp.observed = observed;
  return smp;
}

}  // namespace cinechaser
