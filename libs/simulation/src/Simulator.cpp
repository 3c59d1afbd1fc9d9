#include "OnlineObstacles.h"

#include <cinechaser/pipeline/ChaseNavigator.h>
#include <cinechaser/pipeline/SimulatedVehicle.h>
#include <cinechaser/simulation/Simulator.h>
#include <cinechaser/world/WorldMap.h>

#include <cmath>
#include <memory>
#include <random>
#include <sstream>

namespace cinechaser {
namespace {

bool inWindows(const std::vector<std::pair<double, double>>& w, double t) {
  for (const auto& [a, b] : w)
    if (t >= a && t < b) return true;
  return false;
}

/// The scenario's fields; the collision field is replaced at faults.map_change_time.
struct SimulatedMap : public ObstacleSource {
  const Scenario& sc;
  const SimulationFaults& faults;
  Timestamp start;
  bool changed = false;
  SimulatedMap(const Scenario& s, const SimulationFaults& f, Timestamp t0)
      : sc(s), faults(f), start(t0) {}
  const Esdf& collisionField() const override {
    return changed ? *faults.changed_collision : *sc.collision;
  }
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
  return chaserStart(sc, sc.simulation.harness);
}

RunRecord simulate(const Scenario& sc, const ProgressCallback& progress,
                   const SimulationFaults& faults) {
  const auto& so = sc.simulation;
  const double dt = so.harness.dt;
  RunRecord rec;
  rec.name = sc.name;
  rec.start = timestampFromSeconds(1.0e9);  // fixed epoch: runs are reproducible
  rec.via_points = sc.via_points;
  rec.warnings = sc.warnings;
  const double h = sc.chase.pipeline.target_height;
  const double t_end =
      so.duration > 0 ? so.duration : sc.target.endTime() - sc.target.startTime() + so.tail;
  const double t_target0 = sc.target.startTime();
  {
    std::ostringstream what;
    if (so.duration > 0)
      what << "[simulation] duration = " << so.duration;
    else
      what << "the target path's " << sc.target.endTime() - sc.target.startTime() << " s + tail "
           << so.tail << " s";
    so.harness.requireDuration(t_end, "simulation", what.str());
  }

  // The drone is driven through the ChaseNavigator (the one code path of every client).
  ChaserState start;
  {
    const auto p = chaserStart(sc);
    const auto aim0 = sc.target.position(t_target0);
    start.position = Eigen::Vector3d(p.x, p.y, p.z);
    start.yaw = std::atan2(aim0.y - p.y, aim0.x - p.x);
    start.pitch = sc.chase.camera.pitch_down;
  }
  SimulatedVehicle drone(rec.start, start, so.chaser_model, so.tracking_frequency,
                         so.tracking_damping);
  const bool online = sc.mapping.mode == MappingOptions::Mode::kOnline;
  if (online && faults.changed_collision)
    throw std::invalid_argument(
        "simulate: a map-change fault replaces the known map; with [mapping] mode = online the "
        "map is the drone's own");
  SimulatedMap known_map(sc, faults, rec.start);
  std::unique_ptr<OnlineObstacles> online_map;
  if (online)
    online_map =
        std::make_unique<OnlineObstacles>(sc, drone, rec.start, rec, toTPoint(start.position));
  ObstacleSource& map = online ? static_cast<ObstacleSource&>(*online_map) : known_map;
  // The executed chase is measured on the true fields.
  const auto truth = [&]() -> const Esdf& { return known_map.collisionField(); };
  ObservationQueue observations;
  ChaseNavigator navigator(drone, map, observations);
  navigator.setOptions(sc.chase, sc.navigator);
  navigator.setEventListener(faults.listener);
  navigator.initialize();
  navigator.startChase(sc.via_points);

  std::mt19937 rng(static_cast<unsigned>(so.seed));
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double obs_period = 1.0 / so.observation_rate;
  double next_obs = 0;
  const int steps = static_cast<int>(std::floor(t_end / dt + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double t = i * dt;
    const Timestamp now = addSeconds(rec.start, t);
    const mrpt::math::TPoint3D x_true = sc.target.position(t_target0 + t);
    drone.setTime(now);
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
        if (inWindows(faults.nan_observations, t))
          obs.position.x = std::numeric_limits<double>::quiet_NaN();
        observations.push(obs);
        rec.observations.push_back(obs);
        observed = true;
      }
    }
    navigator.setForcedReplanFailure(inWindows(faults.stage_failures, t));
    if (online_map)
      online_map->navigationStep(navigator);
    else
      navigator.navigationStep();
    recordStep(navigator, t, now, so.harness.plan_sample_dt, rec);
    drone.track(now, dt);
    rec.samples.push_back(sampleChase(t, x_true, h, drone.state(), truth(), *sc.visibility,
                                      sc.chase.camera, observed));
    if (progress && (i % 20 == 0 || i == steps)) progress(t, t_end);
  }
  if (online_map) online_map->finish(so.harness);
  return rec;
}

}  // namespace cinechaser
