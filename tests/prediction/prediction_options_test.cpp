// [prediction] options: Table II defaults, INI round trip, strict loading and validation.
#include <cinechaser/prediction/PredictionOptions.h>
#include <gtest/gtest.h>
#include <mrpt/config/CConfigFileMemory.h>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

TEST(PredictionOptions, DefaultsAreTableII) {
  const PredictionOptions o;
  EXPECT_EQ(o.horizon, 4.0);
  EXPECT_EQ(o.gamma, 0.1);
  EXPECT_EQ(o.rho, 0.2);
  EXPECT_EQ(o.num_observations, 4);
  EXPECT_EQ(o.num_path_points, 7);
  EXPECT_EQ(o.reprediction_tolerance, 1.0);
  EXPECT_EQ(o.via_point_radius, 0.5);
  EXPECT_EQ(o.solver, PredictionSolver::kCeres);
  EXPECT_NO_THROW(o.validate("prediction"));
}

TEST(PredictionOptions, RoundTripsThroughIni) {
  PredictionOptions a;
  a.horizon = 3.0;
  a.gamma = 0.25;
  a.num_observations = 5;
  a.num_path_points = 9;
  a.planar = true;
  a.solver = PredictionSolver::kCovariant;
  a.covariant_step = 0.3;
  mrpt::config::CConfigFileMemory saved;
  a.saveToConfigFile(saved, "prediction");
  // Parse the text as a file would be (MRPT's in-memory write() pads keys, so read it back as
  // text).
  const mrpt::config::CConfigFileMemory cfg(saved.getContent());
  PredictionOptions b;
  loadOptionsStrict(b, cfg, "prediction");
  EXPECT_EQ(b.horizon, 3.0);
  EXPECT_EQ(b.gamma, 0.25);
  EXPECT_EQ(b.num_observations, 5);
  EXPECT_EQ(b.num_path_points, 9);
  EXPECT_TRUE(b.planar);
  EXPECT_EQ(b.solver, PredictionSolver::kCovariant);
  EXPECT_EQ(b.covariant_step, 0.3);
}

TEST(PredictionOptions, StrictLoadingRejectsTyposAndBrokenRules) {
  auto load = [](const std::string& text) {
    mrpt::config::CConfigFileMemory cfg;
    cfg.setContent(text);
    PredictionOptions o;
    loadOptionsStrict(o, cfg, "prediction");
    return o;
  };
  EXPECT_EQ(load("[prediction]\nrho = 0.5\n").rho, 0.5);
  EXPECT_THROW(load("[prediction]\nrhoo = 0.5\n"), ConfigError);
  EXPECT_THROW(load("[prediction]\nrho = 0\n"), ConfigError);
  EXPECT_THROW(load("[prediction]\nsolver = gradient\n"), ConfigError);
  EXPECT_THROW(load("[prediction]\nnum_observations = 7\n"), ConfigError);  // N_T must exceed N_o
  EXPECT_THROW(load("[prediction]\nnum_observations = 1\nnum_path_points = 3\n"), ConfigError);
  EXPECT_THROW(load("[prediction]\nmax_path_points = 5\n"), ConfigError);
  EXPECT_THROW(load("[prediction]\nhorizon = -1\n"), ConfigError);
  EXPECT_THROW(load("[prediction]\nstationary_speed = 0\n"), ConfigError);
  EXPECT_THROW(load("[prediction]\nplanar = maybe\n"), ConfigError);
  EXPECT_TRUE(
      test::throwsMentioning<ConfigError>([&] { load("[prediction]\nobstacle_epsilon = -0.1\n"); },
                                          {"[prediction] obstacle_epsilon = -0.1"}));
}

}  // namespace
}  // namespace cinechaser
