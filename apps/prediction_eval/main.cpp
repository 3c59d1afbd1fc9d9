// prediction_eval: accuracy of the target predictor (paper §III) on a real robot's motion.
// Builds the wall map and the path from a 2D-laser rawlog (LaserScanMapBuilder), places
// via-points along the path, replays it and prints ADE/FDE over 1, 2 and 4 s next to a
// constant-velocity forecast.
#include <cinechaser/core/Options.h>
#include <cinechaser/core/StopSignal.h>
#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/report/PredictionTables.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/LaserScanMapBuilder.h>
#include <mrpt/3rdparty/tclap/CmdLine.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <mrpt/system/os.h>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>

namespace {
const std::string kDefaultRawlog =
    mrpt::system::find_mrpt_shared_dir() +
    "/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog";
}

int main(int argc, char** argv) {
  try {
    TCLAP::CmdLine cmd("Evaluates target prediction on a recorded 2D-laser rawlog", ' ', "0.1");
    TCLAP::ValueArg<std::string> rawlog("r", "rawlog", "rawlog with 2D scans and odometry", false,
                                        kDefaultRawlog, "file", cmd);
    TCLAP::ValueArg<std::string> config(
        "c", "config", "INI with [laser_map], [prediction], [prediction_eval], [via_points]", false,
        "", "file", cmd);
    TCLAP::ValueArg<std::string> defaults("", "write-defaults",
                                          "write the default options to this INI and exit", false,
                                          "", "file", cmd);
    TCLAP::ValueArg<std::string> csv("", "csv", "also write the table as CSV", false, "", "file",
                                     cmd);
    cmd.parse(argc, argv);

    cinechaser::LaserScanMapOptions map_opt;
    cinechaser::PredictionOptions pred_opt;
    pred_opt.planar = true;  // a ground robot
    cinechaser::PredictionEvaluationOptions eval_opt;
    cinechaser::ViaPointPlacementOptions via_opt;
    if (defaults.isSet()) {
      mrpt::config::CConfigFileMemory out;
      map_opt.saveToConfigFile(out, "laser_map");
      pred_opt.saveToConfigFile(out, "prediction");
      eval_opt.saveToConfigFile(out, "prediction_eval");
      via_opt.saveToConfigFile(out, "via_points");
      cinechaser::writeFileAtomic(defaults.getValue(), out.getContent());
      return 0;
    }
    if (config.isSet()) {
      mrpt::config::CConfigFileMemory ini;
      cinechaser::loadIniFileStrict(config.getValue(), ini);
      cinechaser::loadOptionsStrict(map_opt, ini, "laser_map");
      cinechaser::loadOptionsStrict(pred_opt, ini, "prediction");
      cinechaser::loadOptionsStrict(eval_opt, ini, "prediction_eval");
      cinechaser::loadOptionsStrict(via_opt, ini, "via_points");
    }

    // SIGINT/SIGTERM: the map building and the evaluation report no progress, so the watchdog
    // ends the process; the only output (--csv) is written atomically at the end.
    cinechaser::StopSignal::install([](int sig) {
      std::fprintf(stderr,
                   "\nprediction_eval: interrupted by %s: stopped before writing, so it left no "
                   "output\n",
                   cinechaser::StopSignal::name(sig));
    });
    const auto t0 = std::chrono::steady_clock::now();
    const auto builder = cinechaser::LaserScanMapBuilder::fromRawlog(rawlog.getValue(), map_opt);
    const cinechaser::OccupancyGrid grid = builder.grid();
    const cinechaser::Esdf esdf = cinechaser::Esdf::compute(grid);
    const double build_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto& st = builder.stats();
    const auto& g = grid.geometry();
    std::printf(
        "rawlog: %zu entries, %zu scans, %zu odometry steps; ICP %s: %zu accepted, %zu rejected, "
        "correction mean %.3f m max %.3f m\n",
        st.rawlog_entries, st.scans, st.odometry_steps, map_opt.use_icp ? "on" : "off",
        st.icp_accepted, st.icp_rejected, st.mean_icp_correction, st.max_icp_correction);
    std::printf("map: %d x %d x %d cells at %.2f m, %zu occupied; built in %.2f s\n", g.nx, g.ny,
                g.nz, g.resolution, grid.countOccupied(), build_s);

    const cinechaser::TimedPoints path = builder.path();
    const auto via = cinechaser::placeViaPoints(path, via_opt);
    std::printf("path: %zu points over %.1f s; %zu via-points\n", path.size(),
                cinechaser::secondsBetween(path.front().stamp, path.back().stamp), via.size());

    const auto result = cinechaser::evaluatePredictions(path, via, esdf, pred_opt, eval_opt,
                                                        cinechaser::kPredictionHorizons);
    std::printf("predictions: %zu (solver %s), solve time median %.3f ms, max %.3f ms; statuses:",
                result.predictions, cinechaser::toString(pred_opt.solver), result.median_solve_ms,
                result.max_solve_ms);
    for (const auto& [name, count] : result.statuses) std::printf(" %s=%zu", name.c_str(), count);
    std::printf("\n\n%s", cinechaser::predictionMarkdown(result).c_str());
    cinechaser::StopSignal::setWriting(true);
    if (csv.isSet()) cinechaser::writeFileAtomic(csv.getValue(), cinechaser::predictionCsv(result));
    if (cinechaser::StopSignal::received()) {
      std::fprintf(stderr, "prediction_eval: interrupted by %s after the output was written\n",
                   cinechaser::StopSignal::name(cinechaser::StopSignal::received()));
      return 128 + cinechaser::StopSignal::received();
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "prediction_eval: " << e.what() << "\n";
    return 1;
  }
}
