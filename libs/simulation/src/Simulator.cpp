#include <cinechaser/simulation/Simulator.h>
#include <cinechaser/world/Visibility.h>

#include <cmath>
#include <random>

namespace cinechaser {
namespace {

bool inWindows(const std::vector<std::pair<double, double>>& w, double t) {
  for (const auto& [a, b] : w)
    if (t >= a && t < b) return true;
  return false;
}

Eigen::Vector3d E(const mrpt::math::TPoint3D& p) { return {p.x, p.y, p.z}; }
mrpt::math::TPoint3D T(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

mrpt::math::TPoint3D chaserStart(const Scenario& sc) {
  const auto& so = sc.simulation;
  if (so.chaser_start != "behind") return parsePointList(so.chaser_start, "simulation", "chaser_start").at(0);
  auto aim = sc.target.position(sc.target.startTime());
  aim.z += sc.chase.pipeline.target_height;
  // Heading of the target over its first metre of travel.
  Eigen::Vector3d dir(1, 0, 0);
  for (double t = sc.target.startTime(); t <= sc.target.endTime(); t += 0.1) {
    const Eigen::Vector3d d = E(sc.target.position(t)) - E(sc.target.position(sc.target.startTime()));
    if (Eigen::Vector2d(d.x(), d.y()).norm() > 1.0) {
      dir = Eigen::Vector3d(d.x(), d.y(), 0).normalized();
      break;
    }
  }
  const double dist = so.start_distance > 0 ? so.start_distance : sc.chase.preplanner.d_des;
  const double r_safe = sc.chase.preplanner.r_safe;
  // Behind the target; if that spot is not clear and visible, turn around the target.
  const double base = std::atan2(-dir.y(), -dir.x());
  for (int i = 0; i < 72; ++i) {
    const double a = base + (i % 2 ? 1 : -1) * ((i + 1) / 2) * (M_PI / 36);
    const mrpt::math::TPoint3D p{aim.x + dist * std::cos(so.start_elevation) * std::cos(a),
                                 aim.y + dist * std::cos(so.start_elevation) * std::sin(a),
                                 aim.z + dist * std::sin(so.start_elevation)};
    if (sc.collision->distance(p) >= r_safe && visibility(*sc.visibility, p, aim) > 0) return p;
  }
  const double a = base;
  return {aim.x + dist * std::cos(so.start_elevation) * std::cos(a),
          aim.y + dist * std::cos(so.start_elevation) * std::sin(a), aim.z + dist * std::sin(so.start_elevation)};
}

RunRecord simulate(const Scenario& sc, const ProgressCallback& progress, const SimulationFaults& faults) {
  const auto& so = sc.simulation;
  RunRecord rec;
  rec.name = sc.name;
  rec.start = timestampFromSeconds(1.0e9);  // fixed epoch: runs are reproducible
  rec.via_points = sc.via_points;
  const double h = sc.chase.pipeline.target_height;
  const double t_end = so.duration > 0 ? so.duration : sc.target.endTime() - sc.target.startTime() + so.tail;
  const double t_target0 = sc.target.startTime();

  ChasePipeline pipeline(*sc.collision, *sc.visibility, sc.via_points, sc.chase);
  ChaserState state;
  state.position = E(chaserStart(sc));
  {
    const auto aim0 = sc.target.position(t_target0);
    state.yaw = std::atan2(aim0.y - state.position.y(), aim0.x - state.position.x());
  }
  pipeline.reset(rec.start, state);

  std::mt19937 rng(static_cast<unsigned>(so.seed));
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double obs_period = 1.0 / so.observation_rate;
  double next_obs = 0;
  Eigen::Vector3d p = state.position, v = Eigen::Vector3d::Zero();
  const double wn = so.tracking_frequency, zeta = so.tracking_damping;
  const double budget = sc.chase.pipeline.time_budget;
  bool map_changed = false;
  ChaseOptions forced = sc.chase;
  const int steps = static_cast<int>(std::floor(t_end / so.dt + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double t = i * so.dt;
    const Timestamp now = addSeconds(rec.start, t);
    const mrpt::math::TPoint3D x_true = sc.target.position(t_target0 + t);
    mrpt::math::TPoint3D aim = x_true;
    aim.z += h;
    if (!map_changed && faults.changed_collision && faults.map_change_time >= 0 && t >= faults.map_change_time) {
      pipeline.setCollisionField(*faults.changed_collision);
      map_changed = true;
    }
    const Esdf& collision = map_changed ? *faults.changed_collision : *sc.collision;

    bool observed = false;
    if (t + 1e-9 >= next_obs) {
      next_obs += obs_period;
      const bool drop = (so.dropout_probability > 0 && uni(rng) < so.dropout_probability) ||
                        inWindows(faults.dropouts, t);
      if (!drop) {
        TimedPoint obs{now, x_true};
        if (so.noise_std > 0) {
          obs.position.x += so.noise_std * noise(rng);
          obs.position.y += so.noise_std * noise(rng);
          obs.position.z += so.noise_std * noise(rng);
        }
        for (const auto& [to, off] : faults.outliers)
          if (std::abs(to - t) < 0.5 * obs_period) obs.position = obs.position + off;
        if (inWindows(faults.nan_observations, t)) obs.position.x = std::numeric_limits<double>::quiet_NaN();
        pipeline.addObservation(obs);
        rec.observations.push_back(obs);
        observed = true;
      }
    }
    (void)budget;
    (void)forced;
    const StepReport rep = pipeline.step(now);
    if (rep.replanned || rep.fallback != StepReport::Fallback::kNone) {
      ReplanRecord r;
      r.t = t;
      r.status = rep.status;
      r.ok = rep.adopted;
      r.fallback = rep.fallback != StepReport::Fallback::kNone;
      r.new_prediction = rep.new_prediction;
      r.prediction_ms = rep.prediction_ms;
      r.preplanning_ms = rep.preplanning_ms;
      r.smoothing_ms = rep.smoothing_ms;
      r.total_ms = rep.total_ms;
      const double horizon = sc.chase.prediction.horizon;
      for (double s = 0; s <= horizon + 1e-9; s += so.plan_sample_dt)
        r.planned.push_back(T(pipeline.reference(addSeconds(now, s)).position));
      if (rep.preplan) r.viewpoints = rep.preplan->viewpoints;
      r.predicted_target = rep.aim_points;
      rec.replans.push_back(std::move(r));
    }
    const ChaserState ref = pipeline.reference(now);
    if (so.chaser_model == "exact" || i == 0) {
      p = ref.position;
      v = ref.velocity;
    } else {
      const Eigen::Vector3d a = ref.acceleration + wn * wn * (ref.position - p) + 2 * zeta * wn * (ref.velocity - v);
      v += a * so.dt;
      p += v * so.dt;
    }
    RunSample smp;
    smp.t = t;
    smp.target = x_true;
    smp.aim = aim;
    smp.chaser = T(p);
    smp.yaw = ref.yaw;
    smp.psi = visibility(*sc.visibility, smp.chaser, aim);
    smp.phi_chaser = collision.distance(smp.chaser);
    smp.phi_target = sc.visibility->distance(aim);
    smp.line_of_sight_free = smp.psi > 0;
    smp.in_fov = inFieldOfView(sc.camera, smp.chaser, smp.yaw, aim);
    smp.observed = observed;
    rec.samples.push_back(smp);
    if (progress && (i % 20 == 0 || i == steps)) progress(t, t_end);
  }
  return rec;
}

}  // namespace cinechaser
