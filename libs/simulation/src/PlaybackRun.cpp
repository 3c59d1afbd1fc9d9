#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/io/RunOutputFolder.h>
#include <cinechaser/pipeline/ChaseNavigator.h>
#include <cinechaser/simulation/ChaseRun.h>
#include <cinechaser/simulation/PlaybackRun.h>
#include <cinechaser/world/Visibility.h>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace cinechaser {
namespace {

mrpt::math::TPoint3D toPoint(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

/// The replayed drone: it is wherever its commanded reference says at the navigation time.
class PlaybackDrone : public ChaseVehicle {
 public:
  explicit PlaybackDrone(const ChaserState& start, Timestamp t0)
      : now_(t0), plan_(ReferencePlan::hover(t0, start)) {}
  void setTime(Timestamp t) { now_ = t; }
  ChaserState state() const { return plan_.stateAt(now_); }

  bool getCurrentPoseAndTwist(mrpt::poses::CPose3D& pose, mrpt::math::TTwist3D& twist, Timestamp& t) override {
    const ChaserState s = state();
    pose = mrpt::poses::CPose3D(s.position.x(), s.position.y(), s.position.z(), s.yaw, 0, 0);
    twist = mrpt::math::TTwist3D(s.velocity.x(), s.velocity.y(), s.velocity.z(), 0, 0, 0);
    t = now_;
    return true;
  }
  bool sendReference(const ReferencePlan& r) override {
    plan_ = r;
    return true;
  }
  bool stop(const ReferencePlan& braking) override {
    plan_ = braking;
    return true;
  }
  bool emergencyStop() override {
    plan_ = ReferencePlan::hover(now_, state());
    return true;
  }
  Timestamp navigationTime() override { return now_; }

 private:
  Timestamp now_;
  ReferencePlan plan_;
};

std::string fixed(double v, int digits) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

}  // namespace

RunRecord replay(const PlaybackScenario& ps, const ProgressCallback& progress) {
  const Scenario& sc = ps.scenario;
  const TimedPoints& obs = ps.observations;
  if (obs.empty()) throw std::invalid_argument("replay: the playback has no target observations");
  RunRecord rec;
  rec.name = sc.name;
  rec.start = obs.front().stamp;
  rec.via_points = sc.via_points;
  const double h = sc.chase.pipeline.target_height;
  const double dt = ps.playback.dt;
  const double t_end = secondsBetween(rec.start, obs.back().stamp) + ps.playback.tail;

  ChaserState start;
  {
    const auto p = chaserStart(sc);
    start.position = Eigen::Vector3d(p.x, p.y, p.z);
    const auto aim0 = obs.front().position;
    start.yaw = std::atan2(aim0.y - p.y, aim0.x - p.x);
  }
  PlaybackDrone drone(start, rec.start);
  FixedObstacles map(*sc.collision, *sc.visibility);
  ObservationQueue queue;
  ChaseNavigator navigator(drone, map, queue);
  NavigatorOptions nav_opts;
  loadOptionsStrict(nav_opts, sc.config, "navigator");
  navigator.setOptions(sc.chase, nav_opts);
  navigator.initialize();
  if (!navigator.startChase(sc.via_points))
    throw std::runtime_error("replay: the navigator could not start the chase: " + navigator.errorReason().message);

  // One navigation step at `now`; a replan or fallback is recorded.
  auto stepAt = [&](Timestamp now) {
    drone.setTime(now);
    navigator.navigationStep();
    const auto& rep = navigator.lastStepReport();
    if (!rep || (!rep->replanned && rep->fallback == StepReport::Fallback::kNone)) return;
    ReplanRecord r;
    r.t = secondsBetween(rec.start, now);
    r.status = rep->status;
    r.message = rep->message;
    r.ok = rep->adopted;
    r.fallback = rep->fallback;
    r.new_prediction = rep->new_prediction;
    r.prediction_ms = rep->prediction_ms;
    r.preplanning_ms = rep->preplanning_ms;
    r.smoothing_ms = rep->smoothing_ms;
    r.total_ms = rep->total_ms;
    for (double s = 0; s <= sc.chase.prediction.horizon + 1e-9; s += ps.playback.plan_sample_dt)
      r.planned.push_back(toPoint(navigator.reference(addSeconds(now, s)).position));
    if (rep->preplan) r.viewpoints = rep->preplan->viewpoints;
    r.predicted_target = rep->aim_points;
    rec.replans.push_back(std::move(r));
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
    const ChaserState s = drone.state();
    RunSample smp;
    smp.t = t;
    smp.target = sc.target.position(t);
    smp.aim = smp.target;
    smp.aim.z += h;
    smp.chaser = toPoint(s.position);
    smp.yaw = s.yaw;
    smp.psi = visibility(*sc.visibility, smp.chaser, smp.aim);
    smp.phi_chaser = sc.collision->distance(smp.chaser);
    smp.phi_target = sc.visibility->distance(smp.aim);
    smp.line_of_sight_free = smp.psi > 0;
    smp.in_fov = inFieldOfView(sc.camera, smp.chaser, smp.yaw, smp.aim);
    smp.observed = observed;
    rec.samples.push_back(smp);
    if (progress && (i % 20 == 0 || i == steps)) progress(t, t_end);
  }
  return rec;
}

std::string predictionMarkdown(const PredictionEvaluation& e) {
  std::ostringstream os;
  os << "| horizon [s] | subset | cases | ADE pred [m] | ADE CV [m] | FDE pred [m] | FDE CV [m] |\n"
        "|---:|---|---:|---:|---:|---:|---:|\n";
  for (const auto& r : e.rows)
    os << "| " << fixed(r.horizon, 0) << " | " << r.subset << " | " << r.cases << " | " << fixed(r.ade, 3) << " | "
       << fixed(r.ade_cv, 3) << " | " << fixed(r.fde, 3) << " | " << fixed(r.fde_cv, 3) << " |\n";
  return os.str();
}

std::string predictionCsv(const PredictionEvaluation& e) {
  std::ostringstream os;
  os << "horizon_s,subset,cases,ade_m,ade_cv_m,fde_m,fde_cv_m\n";
  for (const auto& r : e.rows)
    os << fixed(r.horizon, 1) << "," << r.subset << "," << r.cases << "," << fixed(r.ade, 4) << ","
       << fixed(r.ade_cv, 4) << "," << fixed(r.fde, 4) << "," << fixed(r.fde_cv, 4) << "\n";
  return os.str();
}

std::string predictionSummaryMarkdown(const std::vector<PlaybackOutput>& runs) {
  std::ostringstream os;
  os << "| run | horizon [s] | cases | ADE pred [m] | ADE CV [m] | FDE pred [m] | FDE CV [m] |\n"
        "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& run : runs) {
    if (!run.prediction) {
      os << "| " << run.name << " | | | " << run.prediction_note << " | | | |\n";
      continue;
    }
    for (const auto& r : run.prediction->rows)
      if (r.subset == "all")
        os << "| " << run.name << " | " << fixed(r.horizon, 0) << " | " << r.cases << " | " << fixed(r.ade, 3) << " | "
           << fixed(r.ade_cv, 3) << " | " << fixed(r.fde, 3) << " | " << fixed(r.fde_cv, 3) << " |\n";
  }
  return os.str();
}

std::string predictionSummaryCsv(const std::vector<PlaybackOutput>& runs) {
  std::ostringstream os;
  os << "run,horizon_s,cases,ade_m,ade_cv_m,fde_m,fde_cv_m\n";
  for (const auto& run : runs) {
    if (!run.prediction) continue;
    for (const auto& r : run.prediction->rows)
      if (r.subset == "all")
        os << run.name << "," << fixed(r.horizon, 1) << "," << r.cases << "," << fixed(r.ade, 4) << ","
           << fixed(r.ade_cv, 4) << "," << fixed(r.fde, 4) << "," << fixed(r.fde_cv, 4) << "\n";
  }
  return os.str();
}

std::string playbackInfoText(const PlaybackScenario& ps) {
  const PlaybackInputStats& st = ps.stats;
  std::ostringstream os;
  os << "rawlog: " << (ps.rawlog_path.empty() ? "(none)" : ps.rawlog_path) << "\n";
  os << "entries: " << st.entries << ", objects: " << st.objects << "\n";
  for (const auto& [cls, n] : st.classes) os << "  " << cls << ": " << n << "\n";
  os << "target source: " << ps.target.source;
  if (!ps.target.sensor_label.empty()) os << " (label '" << ps.target.sensor_label << "')";
  os << "\nrobot path: " << ps.robot.path << ", " << ps.robot_path.size() << " poses";
  if (!st.odometry_source.empty()) os << " (odometry from " << st.odometry_source << ")";
  os << "\n";
  if (st.laser) {
    const auto& l = *st.laser;
    os << "2D scans: " << l.scans << ", odometry steps " << l.odometry_steps << ", ICP accepted " << l.icp_accepted
       << ", rejected " << l.icp_rejected << ", correction mean " << fixed(l.mean_icp_correction, 3) << " m, max "
       << fixed(l.max_icp_correction, 3) << " m\n";
  }
  if (st.floor_path_length)
    os << "planned floor path: " << fixed(*st.floor_path_length, 2) << " m, min clearance "
       << fixed(*st.floor_path_clearance, 2) << " m\n";
  if (st.scans_3d_inserted) os << "3D scans inserted into the OctoMap: " << st.scans_3d_inserted << "\n";
  os << "target candidates: " << st.target_candidates << ", kept: " << ps.observations.size()
     << " (dropped: not finite " << st.dropped_not_finite << ", out of order " << st.dropped_out_of_order
     << ", min_period " << st.dropped_min_period << ", after duration " << st.dropped_after_duration
     << ", no robot pose " << st.dropped_no_robot_pose << ", no landmark " << st.dropped_no_landmark << ")\n";
  if (!ps.observations.empty())
    os << "observed span: " << fixed(secondsBetween(ps.observations.front().stamp, ps.observations.back().stamp), 2)
       << " s, path length " << fixed(ps.scenario.target.length(), 2) << " m, via-points "
       << ps.scenario.via_points.size() << "\n";
  os << "map: " << ps.scenario.world_description << "\n";
  return os.str();
}

PlaybackOutput runPlayback(const PlaybackScenario& ps, const std::string& out_dir, const ProgressCallback& progress) {
  const Scenario& sc = ps.scenario;
  PlaybackOutput out;
  out.name = sc.name;
  out.record = replay(ps, progress);
  out.metrics = computeMetrics(out.record);
  if (ps.playback.evaluate_prediction) {
    try {
      out.prediction = evaluatePredictions(ps.observations, sc.via_points, *sc.collision, sc.chase.prediction,
                                           ps.prediction_eval, kPredictionHorizons);
    } catch (const std::invalid_argument& e) {
      out.prediction_note = std::string("prediction not evaluated: ") + e.what();
    }
  }
  out.directory = writeFolderAtomically(out_dir, sc.name, [&](const std::string& dir) {
    const std::string d = dir + "/";
    FigureOptions fo;
    fo.desired_distance_m = sc.chase.preplanner.d_des;
    writeRunOutputFolder(dir, out.record, &sc.collision_grid, fo);
    writeFileAtomic(d + "config.ini", sc.config.getContent());
    writeFileAtomic(d + kPlaybackInfoFile, playbackInfoText(ps));
    if (out.prediction) {
      writeFileAtomic(d + kPredictionMarkdownFile, predictionMarkdown(*out.prediction));
      writeFileAtomic(d + kPredictionCsvFile, predictionCsv(*out.prediction));
    } else if (!out.prediction_note.empty()) {
      writeFileAtomic(d + kPredictionMarkdownFile, out.prediction_note + "\n");
    }
  });
  return out;
}

}  // namespace cinechaser
