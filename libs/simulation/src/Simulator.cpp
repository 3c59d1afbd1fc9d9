#include <cinechaser/pipeline/ChaseNavigator.h>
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

/// The simulated drone as the navigator's vehicle: it holds the reference it was sent;
/// simulate() moves it along that reference (exactly or by the second-order model).
struct SimulatedDrone : public ChaseVehicle {
  Timestamp now{}, stamp{};
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
  double yaw = 0;
  ReferencePlan plan;
  bool getCurrentPoseAndTwist(mrpt::poses::CPose3D& pose, mrpt::math::TTwist3D& twist, Timestamp& t) override {
    pose = mrpt::poses::CPose3D(p.x(), p.y(), p.z(), yaw, 0, 0);
    twist = mrpt::math::TTwist3D(v.x(), v.y(), v.z(), 0, 0, 0);
    t = stamp;
    return true;
  }
  bool sendReference(const ReferencePlan& r) override {
    plan = r;
    return true;
  }
  bool stop(const ReferencePlan& braking) override {
    plan = braking;
    return true;
  }
  bool emergencyStop() override {
    plan = ReferencePlan::hover(now, plan.stateAt(now));
    return true;
  }
  Timestamp navigationTime() override { return now; }
};

/// The scenario's fields; the collision field is replaced at faults.map_change_time.
struct SimulatedMap : public ObstacleSource {
  const Scenario& sc;
  const SimulationFaults& faults;
  Timestamp start;
  bool changed = false;
  SimulatedMap(const Scenario& s, const SimulationFaults& f, Timestamp t0) : sc(s), faults(f), start(t0) {}
  const Esdf& collisionField() const override { return changed ? *faults.changed_collision : *sc.collision; }
  const Esdf& visibilityField() const override { return *sc.visibility; }
  bool pollUpdate(Timestamp now) override {
    if (changed || !faults.changed_collision || faults.map_change_time < 0 ||
        secondsBetween(start, now) < faults.map_change_time)
      return false;
    changed = true;
    return true;
  }
};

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
    if (sc.collision->contains(p) && sc.collision->distance(p) >= r_safe && visibility(*sc.visibility, p, aim) > 0)
      return p;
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

  // The drone is driven through the ChaseNavigator (the one code path of every client).
  SimulatedDrone drone;
  drone.now = drone.stamp = rec.start;
  drone.p = E(chaserStart(sc));
  {
    const auto aim0 = sc.target.position(t_target0);
    drone.yaw = std::atan2(aim0.y - drone.p.y(), aim0.x - drone.p.x());
  }
  SimulatedMap map(sc, faults, rec.start);
  ObservationQueue observations;
  ChaseNavigator navigator(drone, map, observations);
  NavigatorOptions nav_opts;
  loadOptionsStrict(nav_opts, sc.config, "navigator");
  navigator.setOptions(sc.chase, nav_opts);
  navigator.setEventListener(faults.listener);
  navigator.initialize();
  navigator.startChase(sc.via_points);

  std::mt19937 rng(static_cast<unsigned>(so.seed));
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double obs_period = 1.0 / so.observation_rate;
  double next_obs = 0;
  Eigen::Vector3d& p = drone.p;
  Eigen::Vector3d& v = drone.v;
  const double wn = so.tracking_frequency, zeta = so.tracking_damping;
  const int steps = static_cast<int>(std::floor(t_end / so.dt + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double t = i * so.dt;
    const Timestamp now = addSeconds(rec.start, t);
    const mrpt::math::TPoint3D x_true = sc.target.position(t_target0 + t);
    mrpt::math::TPoint3D aim = x_true;
    aim.z += h;
    drone.now = now;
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
        observations.push(obs);
        rec.observations.push_back(obs);
        observed = true;
      }
    }
    navigator.setForcedReplanFailure(inWindows(faults.stage_failures, t));
    navigator.navigationStep();
    const Esdf& collision = map.collisionField();
    if (navigator.lastStepReport() && (navigator.lastStepReport()->replanned ||
                                       navigator.lastStepReport()->fallback != StepReport::Fallback::kNone)) {
      const StepReport& rep = *navigator.lastStepReport();
      ReplanRecord r;
      r.t = t;
      r.status = rep.status;
      r.message = rep.message;
      r.ok = rep.adopted;
      r.fallback = rep.fallback;
      r.new_prediction = rep.new_prediction;
      r.prediction_ms = rep.prediction_ms;
      r.preplanning_ms = rep.preplanning_ms;
      r.smoothing_ms = rep.smoothing_ms;
      r.total_ms = rep.total_ms;
      const double horizon = sc.chase.prediction.horizon;
      for (double s = 0; s <= horizon + 1e-9; s += so.plan_sample_dt)
        r.planned.push_back(T(navigator.reference(addSeconds(now, s)).position));
      if (rep.preplan) r.viewpoints = rep.preplan->viewpoints;
      r.predicted_target = rep.aim_points;
      rec.replans.push_back(std::move(r));
    }
    const ChaserState ref = drone.plan.stateAt(now);
    if (so.chaser_model == "exact" || i == 0) {
      p = ref.position;
      v = ref.velocity;
    } else {
      const Eigen::Vector3d a = ref.acceleration + wn * wn * (ref.position - p) + 2 * zeta * wn * (ref.velocity - v);
      v += a * so.dt;
      p += v * so.dt;
    }
    drone.yaw = ref.yaw;
    drone.stamp = now;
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
