// cinechaser: closed-loop chase simulation of one scenario, a list of scenarios, or a suite.
//   cinechaser config/default.ini --output-dir out [--set preplanner.w_v=5 ...]
//   cinechaser share/scenarios/table1/suite.ini --output-dir out
//   cinechaser --write-default-config all.ini
#include <cinechaser/core/ProcessStats.h>
#include <cinechaser/core/StopSignal.h>
#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/report/ChaseRun.h>
#include <cinechaser/report/SummaryTable.h>
#include <cinechaser/simulation/Suite.h>
#include <cinechaser/world/MapSourceOptions.h>
#include <cinechaser/world/MappingOptions.h>
#include <cinechaser/world/RasterOptions.h>
#include <mrpt/3rdparty/tclap/CmdLine.h>

#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

using namespace cinechaser;

namespace {

// SIGINT/SIGTERM stop the run at the next progress callback (StopSignal). A run's folder is
// built under a temporary name and renamed when complete, so an interrupted run leaves no
// output and the runs finished before it stay complete. A stop not taken within the watchdog's
// grace (while a scenario loads, inside one long replan) ends the process there: nothing of the
// current run has been written then.
std::atomic<std::size_t> g_completed{0};  // runs written completely

void writeDefaults(const std::string& path) {
  mrpt::config::CConfigFileMemory cfg;
  MapSourceOptions().saveToConfigFile(cfg, "world");
  RasterOptions::collisionDefaults().saveToConfigFile(cfg, "world.collision");
  RasterOptions::visibilityDefaults().saveToConfigFile(cfg, "world.visibility");
  TargetOptions().saveToConfigFile(cfg, "target");
  SimulationOptions().saveToConfigFile(cfg, "simulation");
  MappingOptions().saveToConfigFile(cfg, "mapping");
  OutputOptions().saveToConfigFile(cfg, "output");
  ChaseOptions().save(cfg);
  writeFileAtomic(path,
                  "# cinechaser: every option with its default and meaning.\n" + cfg.getContent());
}

void printMetrics(const RunOutput& r) {
  const auto& m = r.metrics;
  std::printf(
      "  %-22s mean psi %.3f m | occlusion %.2f s | out of FOV %.2f s | flight %.1f m | "
      "min clearance %.3f m | collisions %d | replans %d (failed %d, fallbacks %d) | "
      "replan median %.2f ms, max %.2f ms | preplan budget-limited %d (max gap %.2f %%)\n",
      r.name.c_str(), m.mean_visibility_m, m.occlusion_duration_s, m.out_of_fov_duration_s,
      m.flight_distance_m, m.min_clearance_m, m.collisions, m.replans, m.replan_failures,
      m.fallbacks, m.timing_total_ms.median, m.timing_total_ms.max, m.preplans_budget_limited,
      100.0 * m.preplan_relative_gap_max);
  std::fputs(onlineMapText(m, std::string(25, ' ')).c_str(), stdout);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    TCLAP::CmdLine cmd(
        "cinechaser: visibility-aware chase planner for a camera drone (Jeon & Kim, ICRA 2020)",
        ' ', "0.1");
    TCLAP::UnlabeledMultiArg<std::string> inputs("ini", "scenario or suite INI files", false,
                                                 "file.ini", cmd);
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
    if (inputs.getValue().empty()) throw std::runtime_error("no scenario INI given (see --help)");

    const std::vector<SuiteRun> runs = expandRunInputs(inputs.getValue());
    std::vector<SummaryColumn> columns;
    int failures = 0;                      // runs with collisions
    std::vector<std::string> failed_runs;  // runs whose verdict is failed
    std::string current;
    const StopMessages stop{"cinechaser", runs.size(), out_dir.getValue()};
    StopSignal::install([stop](int sig) {
      std::fputs(stop.forcedStop(sig, "loading or planning", g_completed.load()).c_str(), stderr);
    });
    try {
      for (std::size_t i = 0; i < runs.size(); ++i) {
        StopSignal::throwIfRequested();
        StopSignal::setWriting(false);
        current = runs[i].label.empty() ? runs[i].ini_path : runs[i].label;
        auto overrides = runs[i].overrides;
        for (const auto& s : sets.getValue()) overrides.push_back(s);
        const auto load_start = std::chrono::steady_clock::now();
        const double load_cpu_start = processCpuSeconds();
        Scenario sc = loadScenario(runs[i].ini_path, overrides);
        const std::chrono::duration<double> load_s = std::chrono::steady_clock::now() - load_start;
        if (!runs[i].label.empty()) sc.name = runs[i].label;
        std::printf("[%zu/%zu] %s: %s; target path %.1f m over %.1f s\n", i + 1, runs.size(),
                    sc.name.c_str(), sc.world_description.c_str(), sc.target.length(),
                    sc.target.endTime() - sc.target.startTime());
        std::printf(
            "  start-up: scenario and fields loaded in %.2f s (%.2f s CPU), peak memory %.0f MB\n",
            load_s.count(), processCpuSeconds() - load_cpu_start, peakResidentMemoryMb());
        for (const auto& w : sc.warnings) std::printf("  warning: %s\n", w.c_str());
        std::fflush(stdout);
        current = sc.name;
        const bool show = !quiet.getValue() && sc.simulation.harness.progress;
        const bool tty = ::isatty(::fileno(stderr)) != 0;
        // On a terminal the line is redrawn; in a log, one line per 10 % of the run.
        const auto progressLine = [&](const char* what) {
          return [&, what, last_tenth = -1](double t, double total) mutable {
            StopSignal::throwIfRequested();
            if (!show) return;
            const int tenth = total > 0 ? static_cast<int>(10 * t / total) : 10;
            if (!tty && tenth == last_tenth) return;
            last_tenth = tenth;
            std::fprintf(
                stderr,
                tty ? "\r  %s %6.1f / %6.1f s (%3.0f%%)" : "  %s %6.1f / %6.1f s (%3.0f%%)\n", what,
                t, total, total > 0 ? 100 * t / total : 100.0);
            if (tty && t >= total) std::fprintf(stderr, "\n");
          };
        };
        auto simulating = progressLine("simulating");
        const RunOutput r = runScenario(
            sc, out_dir.getValue(),
            [&](double t, double total) {
              simulating(t, total);
              if (t >= total)
                StopSignal::setWriting(true);  // the simulation ended: writing follows
            },
            progressLine("rendering the video"));
        StopSignal::setWriting(false);
        printMetrics(r);
        std::printf("  verdict: %s\n  outputs: %s/\n", r.verdict.summary().c_str(),
                    r.directory.c_str());
        if (r.metrics.collisions > 0) ++failures;
        if (r.verdict.failed()) failed_runs.push_back(sc.name);
        columns.push_back({sc.name, r.metrics, runs[i].parameters, toString(r.verdict.level)});
        ++g_completed;
      }
      StopSignal::setWriting(true);  // the summary and the exit follow: nothing left to stop
    } catch (const Interrupted&) {
      std::fputs(stop.stoppedRun(StopSignal::received(), current, g_completed.load()).c_str(),
                 stderr);
      return 128 + StopSignal::received();
    }
    if (runs.size() > 1) {
      const SummaryTable table(columns);
      writeSummaryTable(table, out_dir.getValue() + "/summary.md",
                        out_dir.getValue() + "/summary.csv");
      std::printf("\n%s\nsummary: %s/summary.md, %s/summary.csv\n", table.markdown().c_str(),
                  out_dir.getValue().c_str(), out_dir.getValue().c_str());
    }
    if (StopSignal::received()) {  // arrived after the last run was written: all complete
      std::fputs(stop.afterAllRuns(StopSignal::received()).c_str(), stderr);
      return 128 + StopSignal::received();
    }
    const RunsExitStatus exit = runsExitStatus(runs.size(), failures, failed_runs);
    if (exit.status != 0) std::fprintf(stderr, "cinechaser: %s\n", exit.message.c_str());
    return exit.status;
  } catch (const TCLAP::ArgException& e) {
    std::fprintf(stderr, "cinechaser: bad argument %s: %s\n", e.argId().c_str(), e.error().c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cinechaser: error: %s\n", e.what());
    return 1;
  }
}
