// Every option that sizes an allocation or a loop has an upper bound (or, for a step, a lower
// one): a value past it is a ConfigError naming the section, the key, the value and the range,
// and the bound itself is accepted. One test per family of keys.
#include <cinechaser/core/Options.h>
#include <cinechaser/pipeline/PipelineOptions.h>
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/prediction/PredictionOptions.h>
#include <cinechaser/preplanning/PreplanOptions.h>
#include <cinechaser/simulation/PlaybackOptions.h>
#include <cinechaser/simulation/SimulationOptions.h>
#include <cinechaser/smoothing/SmootherOptions.h>
#include <cinechaser/world/LaserScanMapBuilder.h>
#include <gtest/gtest.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <string>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

/// Loads `ini` (the body of [section]) into a default `T`; returns the ConfigError's text, or
/// "" when it loads.
template <typename T>
std::string loadError(const std::string& section, const std::string& ini) {
  T opts;
  const mrpt::config::CConfigFileMemory cfg("[" + section + "]\n" + ini + "\n");
  const std::string text =
      test::errorText<ConfigError>([&] { loadOptionsStrict(opts, cfg, section); });
  return text == "(nothing thrown)" ? "" : text;
}

/// `key = bad` is refused with "[section] key = bad_text: rule"; `key = ok` loads.
template <typename T>
void expectBound(const std::string& section, const std::string& key, const std::string& bad,
                 const std::string& ok, const std::string& rule, const std::string& extra = "") {
  SCOPED_TRACE(section + "." + key);
  const std::string err = loadError<T>(section, extra + key + " = " + bad);
  EXPECT_NE(err.find("[" + section + "] " + key + " = " + bad + ": " + rule), std::string::npos)
      << "got: '" << err << "'";
  EXPECT_EQ(loadError<T>(section, extra + key + " = " + ok), "");
}

TEST(OptionBounds, BufferAndPointCounts) {
  expectBound<PipelineOptions>("pipeline", "buffer_size", "100001", "100000",
                               "must be in [2, 100000]");
  expectBound<PipelineOptions>("pipeline", "teleport_confirmations", "401", "400",
                               "must be in [1, buffer_size]");
  expectBound<PredictionOptions>("prediction", "num_observations", "1001", "1000",
                                 "must be in [2, 1000]",
                                 "num_path_points = 1001\nmax_path_points = 1001\n");
  expectBound<PredictionOptions>("prediction", "num_path_points", "10001", "10000",
                                 "must be > num_observations (N_T > N_o) and <= 10000",
                                 "max_path_points = 10000\n");
  expectBound<PredictionOptions>("prediction", "max_path_points", "10001", "10000",
                                 "must be in [num_path_points, 10000]");
}

TEST(OptionBounds, IterationCapsAndSolveTime) {
  expectBound<PredictionOptions>("prediction", "max_iterations", "100001", "100000",
                                 "must be in [1, 100000]");
  expectBound<PredictionOptions>("prediction", "covariant_max_iterations", "100001", "100000",
                                 "must be in [1, 100000]");
  expectBound<PredictionOptions>("prediction", "max_solve_time", "61", "60", "must be <= 60 s");
  expectBound<SmootherOptions>("smoother", "max_active_set_iterations", "10001", "10000",
                               "must be in [1, 10000]");
  expectBound<SmootherOptions>("smoother", "max_al_iterations", "10001", "10000",
                               "must be in [1, 10000]");
  expectBound<SmootherOptions>("smoother", "max_ceres_iterations", "100001", "100000",
                               "must be in [1, 100000]");
  expectBound<LaserScanMapOptions>("laser_map", "icp_max_iterations", "10001", "10000",
                                   "must be in [1, 10000]");
}

TEST(OptionBounds, SamplingStepsAndRates) {
  expectBound<PipelineOptions>("pipeline", "recovery_window", "10.5", "10", "must be in [0, 10] s");
  expectBound<PipelineOptions>("pipeline", "turn_history", "10.5", "10", "must be in [0, 10] s");
  expectBound<PipelineOptions>("pipeline", "recovery_deceleration", "20.5", "20",
                               "must be in [0, 20] m/s^2");
  const std::string margin = loadError<PipelineOptions>("pipeline", "recovery_margin = 25");
  EXPECT_NE(margin.find("[pipeline] recovery_margin = 25"), std::string::npos) << margin;
  EXPECT_NE(margin.find("must be in [0, 20] deg"), std::string::npos) << margin;
  EXPECT_EQ(loadError<PipelineOptions>("pipeline", "recovery_margin = 20"), "");
  expectBound<PipelineOptions>("pipeline", "clearance_check_dt", "0.0001", "0.001",
                               "must be in [0.001, 1] s");
  expectBound<SmootherOptions>("smoother", "yaw_sample_dt", "0.0001", "0.001",
                               "must be in [0.001, 1] s");
  expectBound<SimulationOptions>("simulation", "plan_sample_dt", "0.001", "0.01",
                                 "must be in [0.01, 10] s");
  expectBound<SimulationOptions>("simulation", "observation_rate", "1001", "1000",
                                 "must be in (0, 1000] Hz");
  expectBound<SimulationOptions>("simulation", "tracking_frequency", "1001", "1000",
                                 "must be in (0, 1000] Hz");
  expectBound<PlaybackTargetOptions>("playback.target", "observation_rate", "1001", "1000",
                                     "must be in (0, 1000] Hz");
  expectBound<PredictionEvaluationOptions>("prediction_eval", "prediction_period", "0.001", "0.01",
                                           "must be finite and >= 0.01 s");
  expectBound<PredictionEvaluationOptions>("prediction_eval", "error_step", "0.0001", "0.001",
                                           "must be finite and >= 0.001 s");
  expectBound<ViaPointPlacementOptions>("via_points", "spacing", "0.001", "0.01",
                                        "must be finite and >= 0.01 m");
}

TEST(OptionBounds, LatticeExtentsAndRanges) {
  // resolution 0.4 (the default): the lattice half-width is at most 64 cells = 25.6 m.
  expectBound<PreplanOptions>("preplanner", "relaxed_d_u", "25.7", "25.6",
                              "must be <= 64 * resolution");
  expectBound<LaserScanMapOptions>("laser_map", "max_range", "1001", "1000",
                                   "must be in (0, 1000] m");
  expectBound<PlaybackOctoMapOptions>("playback.octomap", "max_range", "1001", "1000",
                                      "must be in (0, 1000] m");
}

}  // namespace
}  // namespace cinechaser
