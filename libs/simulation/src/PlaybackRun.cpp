#include "OnlineObstacles.h"

#include <cinechaser/pipeline/ChaseNavigator.h>
#include <cinechaser/pipeline/SimulatedVehicle.h>
#include <cinechaser/simulation/PlaybackRun.h>

#include <cmath>
#include <memory>

namespace cinechaser {

RunRecord replay(const PlaybackScenario& ps, const ProgressCallback& progress) {
  const Scenario& sc = ps.scenario;
  const HarnessOptions& ho = ps.playback.harness;
  const TimedPoints& obs = ps.observations;
  if (obs.empty()) throw std::invalid_argument("replay: the playback has no target observations");
  RunRecord rec;
  rec.name = sc.name;
  rec.start = obs.front().stamp;
  rec.via_points = sc.via_points;
  rec.warnings = sc.warnings;
  const double h = sc.chase.pipeline.target_height;
  const double dt = ho.dt;
  const double t_end = secondsBetween(rec.start, obs.back().stamp) + ps.playback.tail;
  ps.playback.harness.requireDuration(
      t_end, "playback",
      "the observations' span + tail " + std::to_string(ps.playback.tail) + " s");

  ChaserState start;
  {
    const auto p = chaserStart(sc, ho);
    start.position = Eigen::Vector3d(p.x, p.y, p.z);
    const auto aim0 = obs.front().position;
    start.yaw = std::atan2(aim0.y - p.y, aim0.x - p.x);
    start.pitch = sc.chase.camera.pitch_down;
  }
  SimulatedVehicle drone(rec.start, start);
  FixedObstacles known_map(*sc.collision, *sc.visibility);
  std::unique_ptr<OnlineObstacles> online_map;
  if (sc.mapping.mode == MappingOptions::Mode::kOnline)
    online_map =
        std::make_unique<OnlineObstacles>(sc, drone, rec.start, rec, toTPoint(start.position));
  ObstacleSource& map = online_map ? static_cast<ObstacleSource&>(*online_map) : known_map;
  ObservationQueue queue;
  ChaseNavigator navigator(drone, map, queue);
  navigator.setOptions(sc.chase, sc.navigator);
  navigator.initialize();
  if (!navigator.startChase(sc.via_points))
    throw std::runtime_error("replay: the navigator could not start the chase: " +
                             navigator.errorReason().message);

  // One navigation step at `now`, with the drone on its reference there; a replan or fallback is
  // recorded.
  auto stepAt = [&](Timestamp now) {
    drone.setTime(now);
    drone.track(now, dt);
    if (online_map)
      online_map->navigationStep(navigator);
    else
      navigator.navigationStep();
    recordStep(navigator, secondsBetween(rec.start, now), now, ho.plan_sample_dt, rec);
  };

  std::size_t next = 0;
  const int steps = static_cast<int>(std::floor(t_end / dt + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double t = i * dt;
    const Timestamp now = addSeconds(rec.start, t);
    bool observed = false;
    // Every observation up to now, each handed over and acted on at its own stamp.
    while (next < obs.size() && obs[next].stamp <= now) {
      queue.push(obs[next]);
      rec.observations.push_back(obs[next]);
      stepAt(obs[next].stamp);
      ++next;
      observed = true;
    }
    if (!observed) stepAt(now);
    drone.setTime(now);
    drone.track(now, dt);
    rec.samples.push_back(sampleChase(t, sc.target.position(t), h, drone.state(), *sc.collision,
                                      *sc.visibility, sc.chase.camera, observed));
    if (progress && (i % 20 == 0 || i == steps)) progress(t, t_end);
  }
  if (online_map) online_map->finish(ho);
  return rec;
}

}  // namespace cinechaser
