#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/io/TextFormat.h>
#include <cinechaser/report/ChaseRun.h>
#include <cinechaser/report/PredictionTables.h>
#include <cinechaser/report/RunOutputFolder.h>
#include <cinechaser/report/RunScene.h>

#include <filesystem>

#include <functional>
#include <sstream>
#include <stdexcept>

namespace cinechaser {
namespace {

using textformat::formatFixed;

// Problems with the output found before the run, not after it; returns the [output] options.
OutputOptions requireRunFolder(const Scenario& sc, const std::string& out_dir) {
  if (const std::string problem = runNameProblem(sc.name); !problem.empty())
    throw std::invalid_argument("run name '" + sc.name + "' " + problem);
  OutputOptions output;
  loadOptionsStrict(output, sc.config, "output");
  requireWritableFolder(out_dir);
  return output;
}

FigureOptions figureOptions(const Scenario& sc) {
  FigureOptions fo;
  fo.desired_distance_m = sc.chase.preplanner.d_des;
  return fo;
}

// The metrics and the verdict of a recorded run.
void assess(RunOutput& out) {
  out.metrics = computeMetrics(out.record);
  out.verdict = computeVerdict(out.record, out.metrics);
}

// Writes the run folder: writeRunOutputFolder's files, config.ini, the footage, then `extra(dir)`.
void writeRun(const Scenario& sc, const std::string& out_dir, RunOutput& out,
              const OutputOptions& output, const ProgressCallback& render_progress,
              const std::function<void(const std::string& dir)>& extra = {}) {
  out.directory = writeFolderAtomically(out_dir, sc.name, [&](const std::string& dir) {
    writeRunOutputFolder(dir, out.record, &sc.collision_grid, figureOptions(sc));
    writeFileAtomic(dir + "/config.ini", sc.config.getContent());
    writeRunFootage(dir, sc, out.record, output, render_progress);
    if (extra) extra(dir);
  });
}

}  // namespace

std::vector<std::string> writeRunFootage(const std::string& dir, const Scenario& sc,
                                         const RunRecord& run, const OutputOptions& output,
                                         const ProgressCallback& render_progress) {
  std::vector<std::string> written;
  if (output.video != VideoMode::kOff && !run.samples.empty()) {
    FootageInput in;
    in.run = &run;
    in.world.field = sc.visibility.get();  // the floor is the ground plane
    // The grid the field was computed from (one field for both when they are shared).
    in.voxels = sc.visibility == sc.collision ? &sc.collision_grid : &sc.visibility_grid;
    in.world.ground_z = groundHeight(sc.collision_grid);
    in.grid = &sc.collision_grid;
    in.camera = sc.chase.camera;
    in.figures = figureOptions(sc);
    written = writeFootage(dir, in, output, render_progress);
  }
  if (output.scene3d) {
    const std::string path = (std::filesystem::path(dir) / kRunSceneFile).string();
    writeRunScene(path, *buildRunScene(run, &sc.collision_grid, sc.chase.camera));
    written.push_back(path);
  }
  return written;
}

RunOutput runScenario(const Scenario& sc, const std::string& out_dir,
                      const ProgressCallback& progress, const ProgressCallback& render_progress) {
  RunOutput out;
  out.name = sc.name;
  const OutputOptions output = requireRunFolder(sc, out_dir);
  out.record = simulate(sc, progress);
  assess(out);
  writeRun(sc, out_dir, out, output, render_progress);
  return out;
}

std::string playbackInfoText(const PlaybackScenario& ps) {
  const PlaybackInputStats& st = ps.stats;
  std::ostringstream os;
  os << "rawlog: " << (ps.rawlog_path.empty() ? "(none)" : ps.rawlog_path) << "\n";
  os << "entries: " << st.entries << ", objects: " << st.objects << "\n";
  for (const auto& [cls, n] : st.classes) os << "  " << cls << ": " << n << "\n";
  os << "target source: " << toString(ps.target.source);
  if (!ps.target.sensor_label.empty()) os << " (label '" << ps.target.sensor_label << "')";
  os << "\nrobot path: " << toString(ps.robot.path) << ", " << ps.robot_path.size() << " poses";
  if (!st.odometry_source.empty()) os << " (odometry from " << st.odometry_source << ")";
  os << "\n";
  if (st.laser) {
    const auto& l = *st.laser;
    os << "2D scans: " << l.scans << ", odometry steps " << l.odometry_steps << ", ICP accepted "
       << l.icp_accepted << ", rejected " << l.icp_rejected << ", correction mean "
       << formatFixed(l.mean_icp_correction, 3) << " m, max "
       << formatFixed(l.max_icp_correction, 3) << " m\n";
  }
  if (st.floor_path_length)
    os << "planned floor path: " << formatFixed(*st.floor_path_length, 2) << " m, min clearance "
       << formatFixed(*st.floor_path_clearance, 2) << " m\n";
  if (st.scans_3d_inserted)
    os << "3D scans inserted into the OctoMap: " << st.scans_3d_inserted << "\n";
  os << "target candidates: " << st.target_candidates << ", kept: " << ps.observations.size()
     << " (dropped: not finite " << st.dropped_not_finite << ", far outside the map "
     << st.dropped_far_from_map << ", out of order " << st.dropped_out_of_order << ", min_period "
     << st.dropped_min_period << ", after duration " << st.dropped_after_duration
     << ", no robot pose " << st.dropped_no_robot_pose << ", no landmark " << st.dropped_no_landmark
     << ")\n";
  if (!ps.observations.empty())
    os << "observed span: "
       << formatFixed(secondsBetween(ps.observations.front().stamp, ps.observations.back().stamp),
                      2)
       << " s, path length " << formatFixed(ps.scenario.target.length(), 2) << " m, via-points "
       << ps.scenario.via_points.size() << "\n";
  os << "map: " << ps.scenario.world_description << "\n";
  return os.str();
}

PlaybackOutput runPlayback(const PlaybackScenario& ps, const std::string& out_dir,
                           const ProgressCallback& progress,
                           const ProgressCallback& render_progress) {
  const Scenario& sc = ps.scenario;
  PlaybackOutput out;
  out.name = sc.name;
  const OutputOptions output = requireRunFolder(sc, out_dir);
  out.record = replay(ps, progress);
  assess(out);
  if (ps.playback.evaluate_prediction) {
    try {
      out.prediction =
          evaluatePredictions(ps.observations, sc.via_points, *sc.collision, sc.chase.prediction,
                              ps.prediction_eval, kPredictionHorizons);
    } catch (const std::invalid_argument& e) {
      out.prediction_note = std::string("prediction not evaluated: ") + e.what();
    }
  }
  writeRun(sc, out_dir, out, output, render_progress, [&](const std::string& dir) {
    const std::string d = dir + "/";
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
