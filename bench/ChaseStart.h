#pragma once
// Shared by the benchmarks that time replans of a running chase.
#include <cinechaser/simulation/Scenario.h>
#include <cinechaser/simulation/Simulator.h>

#include <Eigen/Core>
#include <memory>

namespace cinechaser {

/// A chase pipeline on the fields `collision` and `visibility`, reset at the scenario's chaser
/// start at `t0`, fed the target's first 2 s at 10 Hz and stepped once; `t` is set to the chase
/// time reached [s since t0].
inline std::unique_ptr<ChasePipeline> startChase(const Scenario& sc, const Esdf& collision,
                                                 const Esdf& visibility, Timestamp t0, double& t) {
  auto p = std::make_unique<ChasePipeline>(collision, visibility, sc.via_points, sc.chase);
  ChaserState s;
  const auto c = chaserStart(sc);
  s.position = Eigen::Vector3d(c.x, c.y, c.z);
  p->reset(t0, s);
  for (t = 0; t < 2.0; t += 0.1) p->addObservation({addSeconds(t0, t), sc.target.position(t)});
  p->step(addSeconds(t0, t));
  return p;
}

}  // namespace cinechaser
