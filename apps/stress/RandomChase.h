#pragma once
// Seeded random dense worlds with a random ground-target route through random via-points,
// written as ordinary scenario files (so any world can be re-run with the cinechaser app).
#include <cinechaser/simulation/Scenario.h>

#include <string>

namespace cinechaser {

/// Shape of the random chases.
struct RandomChaseSpec {
  double half_extent = 9.0;  ///< [m] the world is [-h, h]^2 (plus a 7 m tall air space)
  int min_obstacles = 28;    ///< [-] solids per world, drawn in [min, max]
  int max_obstacles = 45;
  int via_points = 4;      ///< [-] random via-points the target passes (after its start)
  double min_leg = 4.0;    ///< [m] least straight distance between consecutive via-points
  double min_speed = 0.3;  ///< [m/s] target speed, drawn in [min, max]
  double max_speed = 0.8;
  int route_covers = 3;  ///< [-] raised slabs laid across the target's route (it passes under them)
  int loops = 1;         ///< [-] the route start -> via-points -> start repeated this often (soak)
  double target_height = 0.3;  ///< [m] z of the ground target
};

/// What generateRandomChase wrote and how hard it was.
struct RandomChase {
  std::string scenario_ini;  ///< the scenario file (includes config/planner.ini)
  std::string world_ini;     ///< the primitive world it names
  int obstacles = 0;
  double footprint_fraction = 0;  ///< [-] part of the ground covered by solids
  double route_length = 0;        ///< [m] target path length
  int attempts = 0;   ///< [-] worlds drawn until one had a route and a clear chaser start
  Scenario scenario;  ///< the loaded scenario
};

/// Draws world `seed` (deterministic), routes a target through it on a clearance grid (A*,
/// then shortcut), and writes `<dir>/world_<seed>.ini` and `<dir>/chase_<seed>.ini`, which
/// include `planner_ini`. Redraws (counted in attempts) until the route exists and the
/// scenario's chaser start is clear of obstacles by r_safe. Throws std::runtime_error after
/// 50 attempts.
RandomChase generateRandomChase(unsigned seed, const RandomChaseSpec& spec, const std::string& dir,
                                const std::string& planner_ini);

}  // namespace cinechaser
