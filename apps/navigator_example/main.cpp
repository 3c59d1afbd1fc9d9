// How to plug cinechaser::ChaseNavigator into your own drone (headless, tiny synthetic world).
#include <cinechaser/pipeline/ChaseNavigator.h>
#include <cinechaser/pipeline/SimulatedVehicle.h>

#include <cstdio>

using namespace cinechaser;

// 1. Your vehicle implements ChaseVehicle: it reports its pose and accepts references. Here
//    the library's SimulatedVehicle stands in for it: it follows its references perfectly.

// 2. Optional: react to navigation events.
struct Printer : ChaseEventListener {
  void onViaPointReached(Timestamp, std::size_t i) override {
    std::printf("via-point %zu reached\n", i);
  }
};

int main() {
  // 3. The obstacle map: a 10 m x 10 m x 4 m grid with one 2 m x 1 m x 2 m block.
  OccupancyGrid grid(GridGeometry::covering({-5, -5, 0}, {5, 5, 4}, 0.2));
  for (int k = 0; k < 10; ++k)
    for (int j = 20; j < 25; ++j)
      for (int i = 20; i < 30; ++i) grid.setCell(i, j, k, OccupancyGrid::kOccupied);
  const Esdf phi = Esdf::compute(grid);
  FixedObstacles obstacles(phi, phi);
  ObservationQueue target;  // 4. push detections here
  ChaserState start;        // the drone hovers behind the target's start
  start.position = {-4.2, -2, 1.5};
  SimulatedVehicle drone(timestampFromSeconds(0), start);
  Printer printer;
  ChaseNavigator nav(drone, obstacles, target);  // 5. wire, initialize, start, step
  nav.setEventListener(&printer);
  nav.initialize();
  nav.startChase({{1, -2, 0.3}, {3, -2, 0.3}});
  for (double t = 0; t <= 14; t += 0.05) {
    const Timestamp now = timestampFromSeconds(t);
    drone.setTime(now);  // the simulated clock; the drone flies to where its reference is
    drone.track(now, 0.05);
    target.push({now, {-2 + 0.4 * (t < 12 ? t : 12), -2, 0.3}});  // the detector's output
    nav.navigationStep();
  }
  const auto p = drone.state().position;
  std::printf("state %s, drone at (%.2f %.2f %.2f), clearance %.2f m\n", toString(nav.state()),
              p.x(), p.y(), p.z(), phi.distance({p.x(), p.y(), p.z()}));
  return nav.state() == ChaseNavigator::State::kError ? 1 : 0;
}
