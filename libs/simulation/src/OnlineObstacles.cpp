#include "OnlineObstacles.h"

#include "MappingSection.h"

#include <cinechaser/core/ProcessStats.h>
#include <cinechaser/world/WorldMap.h>
#include <mrpt/system/CTicTac.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace cinechaser {
namespace {

/// The online map's start: the prior, the start bubble, and the visibility raster's floor (the
/// cells [world.visibility] frees although [world.collision] has them occupied) kept free.
/// The map's grid is onlineMapGeometry of the true one; its cells take the floor from the true
/// cell holding their centre.
OnlineMapSetup onlineSetup(const Scenario& sc, const mrpt::math::TPoint3D& start) {
  OnlineMapSetup s;
  const GridGeometry& truth = sc.collision_grid.geometry();
  s.geometry = onlineMapGeometry(truth);
  s.prior = sc.mapping_prior.get();
  const GridGeometry& g = s.geometry;
  s.visibility_ignored.assign(g.size(), 0);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const auto c = truth.cellOf(g.cellCenter(i, j, k));
        if (!truth.validCell(c[0], c[1], c[2])) continue;
        const std::size_t n = truth.index(c[0], c[1], c[2]);
        s.visibility_ignored[g.index(i, j, k)] =
            sc.collision_grid.cellAtIndex(n) == OccupancyGrid::kOccupied &&
            sc.visibility_grid.cellAtIndex(n) == OccupancyGrid::kFree;
      }
  s.start = start;
  s.start_bubble = sc.mapping.start_bubble;
  s.max_range = sc.mapping.range;
  s.esdf.max_distance = sc.mapping.field_cap;  // else the known map's EsdfOptions defaults
  s.capToReaders(sc.chase.prediction.obstacle_epsilon);
  return s;
}

/// Wall and thread CPU time since construction, in ms.
struct CycleClock {
  mrpt::system::CTicTac wall;
  double cpu0 = threadCpuSeconds();
  double wallMs() const { return 1e3 * wall.Tac(); }
  double cpuMs() const { return 1e3 * (threadCpuSeconds() - cpu0); }
};

}  // namespace

OnlineObstacles::OnlineObstacles(const Scenario& sc, const SimulatedVehicle& drone, Timestamp start,
                                 RunRecord& rec, const mrpt::math::TPoint3D& chaser_start)
    : sc_(sc),
      drone_(drone),
      start_(start),
      rec_(rec),
      map_(onlineSetup(sc, chaser_start)),
      sensor_(sc.collision_grid, sc.mapping) {}

bool OnlineObstacles::pollUpdate(Timestamp now) {
  const double t = secondsBetween(start_, now);
  if (t + 1e-9 < next_scan_) return false;
  while (next_scan_ <= t + 1e-9) next_scan_ += 1.0 / sc_.mapping.rate;
  const ChaserState& c = drone_.state();
  SensorPose pose;
  pose.position = toTPoint(c.position);
  std::optional<mrpt::math::TPoint3D> forecast_end;
  if (sc_.mapping.look == MappingOptions::Look::kForecast && !replan_failed_ && navigator_ &&
      navigator_->pipeline()) {
    const std::optional<PredictionResult>& forecast = navigator_->pipeline()->prediction();
    if (forecast && forecast->usable())
      forecast_end = forecast->positionAt(addSeconds(now, sc_.chase.prediction.horizon));
  }
  pose.yaw = sensorYaw(sc_.mapping.look, pose.position, c.velocity.head<2>(), c.yaw, forecast_end,
                       rec_.scans.size());
  pose.pitch_down = sc_.chase.camera.pitchOf(c.pitch);
  const CycleClock sensing;
  DepthScan scan = sensor_.scan(pose);
  sense_ms_ = sensing.wallMs();
  sense_cpu_ms_ = sensing.cpuMs();
  const double cpu0 = threadCpuSeconds();
  const MapUpdateStats st = map_.insert(scan.world);
  ScanRecord r;
  r.update_cpu_ms = 1e3 * (threadCpuSeconds() - cpu0);
  r.t = t;
  r.origin = pose.position;
  r.yaw = pose.yaw;
  r.pitch_down = pose.pitch_down;
  r.points = std::move(scan.sensor_hits);
  r.rays = sensor_.directions().size();
  r.changed_cells = st.collision_changes + st.visibility_changes;
  r.insert_ms = st.insert_ms;
  r.fields_ms = st.fields_ms;
  r.update_ms = st.insert_ms + st.fields_ms;
  rec_.scans.push_back(std::move(r));
  return st.changed();
}

void OnlineObstacles::navigationStep(ChaseNavigator& navigator) {
  const std::size_t scans = rec_.scans.size();
  navigator_ = &navigator;
  const CycleClock step;
  navigator.navigationStep();
  const std::optional<StepReport>& report = navigator.lastStepReport();
  if (report && report->status != ReplanStatus::kNotDue)
    replan_failed_ = report->status != ReplanStatus::kOk;
  if (rec_.scans.size() == scans) return;
  ScanRecord& r = rec_.scans.back();
  r.cycle_ms = std::max(0.0, step.wallMs() - sense_ms_);
  r.cycle_cpu_ms = std::max(0.0, step.cpuMs() - sense_cpu_ms_);
}

void OnlineObstacles::finish(const HarnessOptions& harness) {
  rec_.online_map = std::make_shared<const OccupancyGrid>(map_.knownGrid());
  rec_.envelope_seen_fraction =
      map_.knownFraction(flightEnvelope(sc_.target.points(), sc_.chase, harness).box);
}

}  // namespace cinechaser
