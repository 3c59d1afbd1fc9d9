// cinechaser_playback: replays recorded sequences (MRPT rawlogs) through the chase planner.
//   cinechaser_playback share/playback/sena_faculty.ini --output-dir out [--set
//   playback.duration=20 ...] cinechaser_playback share/playback/batch.ini --output-dir out      (a
//   [suite] list: summary tables) cinechaser_playback --write-default-config all.ini
#include <cinechaser/core/ProcessStats.h>
#include <cinechaser/core/StopSignal.h>
#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/pipeline/NavigatorOptions.h>
#include <cinechaser/report/ChaseRun.h>
#include <cinechaser/report/PredictionTables.h>
#include <cinechaser/report/SummaryTable.h>
#include <cinechaser/simulation/Suite.h>
#include <cinechaser/world/MapSourceOptions.h>
#include <cinechaser/world/MappingOptions.h>
#include <cinechaser/world/RasterOptions.h>
#include <mrpt/3rdparty/tclap/CmdLine.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>

using namespace cinechaser;

namespace {

// SIGINT/SIGTERM stop the replay at the next progress callback (StopSignal); the run's folder
// is only renamed into place once complete, so an interrupted run leaves no output. A stop not
// taken within the watchdog's grace (loading the rawlog, building the map) ends the process.
std::atomic<std::size_t> g_completed{0};  // runs written completely

void writeDefaults(const std::string& path) {
  mrpt::config::CConfigFileMemory cfg;
  PlaybackOptions().saveToConfigFile(cfg, "playback");
  PlaybackTargetOptions().saveToConfigFile(cfg, "playback.target");
  PlaybackRobotOptions().saveToConfigFile(cfg, "playback.robot");
  PlaybackMapOptions().saveToConfigFile(cfg, "playback.map");
  PlaybackOctoMapOptions().saveToConfigFile(cfg, "playback.octomap");
  MapSourceOptions().saveToConfigFile(cfg, "world");
  RasterOptions::collisionDefaults().saveToConfigFile(cfg, "world.collision");
  RasterOptions::visibilityDefaults().saveToConfigFile(cfg, "world.visibility");
  LaserScanMapOptions().saveToConfigFile(cfg, "laser_map");
  ChaseOptions().save(cfg);
  NavigatorOptions().saveToConfigFile(cfg, "navigator");
  PredictionEvaluationOptions().saveToConfigFile(cfg, "prediction_eval");
  ViaPointPlacementOptions().saveToConfigFile(cfg, "via_points");
  MappingOptions().saveToConfigFile(cfg, "mapping");
  OutputOptions().saveToConfigFile(cfg, "output");
  writeFileAtomic(path, "# cinechaser_playback: every option with its default and meaning.\n" +
                            cfg.getContent());
}

/// "[#####.....] 3/8 name  12.0/58.8 s" on stderr (the run bar of a batch, the time of a run).
void progressLine(std::size_t run, std::size_t runs, const std::string& name, double t,
                  double total) {
  constexpr int kWidth = 30;
  const double frac =
      (static_cast<double>(run) + (total > 0 ? std::min(1.0, t / total) : 1.0)) / runs;
  const int filled = static_cast<int>(frac * kWidth + 0.5);
  std::fprintf(stderr, "\r[%s%s] %zu/%zu %-24s %6.1f / %6.1f s", std::string(filled, '#').c_str(),
               std::string(kWidth - filled, '.').c_str(), run + 1, runs, name.c_str(), t, total);
}

void printRun(const PlaybackOutput& r) {
  const auto& m = r.metrics;
  std::printf(
      "  %s: mean psi %.3f m | occlusion %.2f s | out of FOV %.2f s | flight %.1f m | min "
      "clearance %.3f m | "
      "collisions %d | replans %d (failed %d, fallbacks %d) | replan median %.2f ms, max %.2f ms | "
      "preplan budget-limited %d (max gap %.2f %%) | %.1f s\n",
      r.name.c_str(), m.mean_visibility_m, m.occlusion_duration_s, m.out_of_fov_duration_s,
      m.flight_distance_m, m.min_clearance_m, m.collisions, m.replans, m.replan_failures,
      m.fallbacks, m.timing_total_ms.median, m.timing_total_ms.max, m.preplans_budget_limited,
      100.0 * m.preplan_relative_gap_max, m.sim_duration_s);
  std::fputs(onlineMapText(m, "  ").c_str(), stdout);
  if (r.prediction) {
    for (const auto& row : r.prediction->rows)
      if (row.subset == "all")
        std::printf("  prediction %.0f s: %zu cases, ADE %.3f m (CV %.3f), FDE %.3f m (CV %.3f)\n",
                    row.horizon, row.cases, row.ade, row.ade_cv, row.fde, row.fde_cv);
  } else if (!r.prediction_note.empty()) {
    std::printf("  %s\n", r.prediction_note.c_str());
  }
  std::printf("  verdict: %s\n  outputs: %s/\n", r.verdict.summary().c_str(), r.directory.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  try {
    TCLAP::CmdLine cmd(
        "cinechaser_playback: replays MRPT rawlogs through the chase planner and evaluates it", ' ',
        "0.1");
    TCLAP::UnlabeledMultiArg<std::string> inputs(
        "ini", "playback INI files, or [suite] lists of them", false, "file.ini", cmd);
    TCLAP::ValueArg<std::string> out_dir("o", "output-dir", "folder for the outputs", false,
                                         "output", "dir", cmd);
    TCLAP::ValueArg<std::string> defaults("", "write-default-config",
                                          "write every option with its comment to FILE and exit",
                                          false, "", "FILE", cmd);
    TCLAP::MultiArg<std::string> sets("", "set",
                                      "override an option: section.key=value (repeatable)", false,
                                      "section.key=value", cmd);
    TCLAP::SwitchArg quiet("q", "quiet", "no progress line", cmd);
    cmd.parse(argc, argv);

    if (defaults.isSet()) {
      writeDefaults(defaults.getValue());
      std::printf("wrote %s\n", defaults.getValue().c_str());
      return 0;
    }
    if (inputs.getValue().empty()) throw std::runtime_error("no playback INI given (see --help)");

    const std::vector<SuiteRun> runs = expandRunInputs(inputs.getValue());
    std::vector<SummaryColumn> columns;
    std::vector<PredictionSummaryRow> predictions;
    int failures = 0;                      // runs with collisions
    std::vector<std::string> failed_runs;  // runs whose verdict is failed
    std::string current;
    const StopMessages stop{"cinechaser_playback", runs.size(), out_dir.getValue()};
    StopSignal::install([stop](int sig) {
      std::fputs(stop.forcedStop(sig, "loading or replaying", g_completed.load()).c_str(), stderr);
    });
    try {
      for (std::size_t i = 0; i < runs.size(); ++i) {
        StopSignal::throwIfRequested();
        current = runs[i].label.empty() ? runs[i].ini_path : runs[i].label;
        auto overrides = runs[i].overrides;
        for (const auto& s : sets.getValue()) overrides.push_back(s);
        const auto load_start = std::chrono::steady_clock::now();
        const double load_cpu_start = processCpuSeconds();
        PlaybackScenario ps = loadPlaybackScenario(runs[i].ini_path, overrides);
        const std::chrono::duration<double> load_s = std::chrono::steady_clock::now() - load_start;
        if (!runs[i].label.empty()) ps.scenario.name = runs[i].label;
        const auto& name = ps.scenario.name;
        std::printf(
            "[%zu/%zu] %s: %zu target observations over %.1f s (%s), %zu via-points; map: %s\n",
            i + 1, runs.size(), name.c_str(), ps.observations.size(),
            secondsBetween(ps.observations.front().stamp, ps.observations.back().stamp),
            toString(ps.target.source), ps.scenario.via_points.size(),
            ps.scenario.world_description.c_str());
        if (const std::string dropped = droppedObservationsText(ps.stats); !dropped.empty())
          std::printf("  warning: dropped %s\n", dropped.c_str());
        std::printf(
            "  start-up: sequence and fields loaded in %.2f s (%.2f s CPU), peak memory %.0f MB\n",
            load_s.count(), processCpuSeconds() - load_cpu_start, peakResidentMemoryMb());
        for (const auto& w : ps.scenario.warnings) std::printf("  warning: %s\n", w.c_str());
        std::fflush(stdout);
        const bool show = !quiet.getValue() && ps.playback.harness.progress;
        current = name;
        bool rendering = false;
        PlaybackOutput r = runPlayback(
            ps, out_dir.getValue(),
            [&](double t, double total) {
              StopSignal::throwIfRequested();
              if (t >= total) StopSignal::setWriting(true);  // the replay ended: writing follows
              if (show) progressLine(i, runs.size(), name, t, total);
            },
            [&](double t, double total) {
              StopSignal::throwIfRequested();
              if (!show) return;
              if (!rendering) std::fprintf(stderr, "\n");
              rendering = true;
              std::fprintf(stderr, "\r  rendering the video %6.1f / %6.1f s", t, total);
            });
        StopSignal::setWriting(false);
        if (show) std::fprintf(stderr, "\n");
        printRun(r);
        if (r.metrics.collisions > 0) ++failures;
        if (r.verdict.failed()) failed_runs.push_back(name);
        columns.push_back({name, r.metrics, runs[i].parameters, toString(r.verdict.level)});
        predictions.push_back({name, std::move(r.prediction), r.prediction_note});
        ++g_completed;
      }
      StopSignal::setWriting(true);  // the summary and the exit follow: nothing left to stop
    } catch (const Interrupted&) {
      std::fputs(stop.stoppedRun(StopSignal::received(), current, g_completed.load()).c_str(),
                 stderr);
      return 128 + StopSignal::received();
    }
    if (runs.size() > 1) {
      const std::string d = out_dir.getValue() + "/";
      const SummaryTable table(columns);
      writeSummaryTable(table, d + "summary.md", d + "summary.csv");
      writeFileAtomic(d + "prediction_summary.md", predictionSummaryMarkdown(predictions));
      writeFileAtomic(d + "prediction_summary.csv", predictionSummaryCsv(predictions));
      std::printf(
          "\n%s\n%s\nsummary: %ssummary.md, %ssummary.csv, %sprediction_summary.md, "
          "%sprediction_summary.csv\n",
          table.markdown().c_str(), predictionSummaryMarkdown(predictions).c_str(), d.c_str(),
          d.c_str(), d.c_str(), d.c_str());
    }
    if (StopSignal::received()) {  // arrived after the last run was written: all complete
      std::fputs(stop.afterAllRuns(StopSignal::received()).c_str(), stderr);
      return 128 + StopSignal::received();
    }
    const RunsExitStatus exit = runsExitStatus(runs.size(), failures, failed_runs);
    if (exit.status != 0) std::fprintf(stderr, "cinechaser_playback: %s\n", exit.message.c_str());
    return exit.status;
  } catch (const TCLAP::ArgException& e) {
    std::fprintf(stderr, "cinechaser_playback: bad argument %s: %s\n", e.argId().c_str(),
                 e.error().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cinechaser_playback: error: %s\n", e.what());
    return 1;
  }
}
