#include <cinechaser/preplanning/PreplanOptions.h>
#include <gtest/gtest.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <cmath>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

constexpr double kAngleTol = 1e-12;  // [rad] degree <-> radian round trip

TEST(PreplanOptions, DefaultsAreTableTwoAndValid) {
  const PreplanOptions o;
  EXPECT_NO_THROW(o.validate("preplanner"));
  EXPECT_EQ(o.N, 4);
  EXPECT_DOUBLE_EQ(o.resolution, 0.4);
  EXPECT_DOUBLE_EQ(o.d_des, 2.5);
  EXPECT_DOUBLE_EQ(o.d_max, 2.0);
  EXPECT_DOUBLE_EQ(o.d_l, 1.0);
  EXPECT_DOUBLE_EQ(o.d_u, 4.0);
  EXPECT_DOUBLE_EQ(o.r_safe, 0.3);
  EXPECT_DOUBLE_EQ(o.r_c, 0.2);
  EXPECT_DOUBLE_EQ(o.w_d, 5.5);
  EXPECT_DOUBLE_EQ(o.w_v, 1.0);
  EXPECT_NEAR(o.elevation_min, 20.0 * M_PI / 180, kAngleTol);
  EXPECT_NEAR(o.elevation_max, 70.0 * M_PI / 180, kAngleTol);
  EXPECT_EQ(o.cost, PreplanOptions::CostVariant::kFootage);
  EXPECT_EQ(o.search, PreplanOptions::Search::kBounded);
  EXPECT_EQ(o.time_budget, PreplanOptions::kAutoBudget);
  EXPECT_EQ(o.work_budget, 0);
  EXPECT_DOUBLE_EQ(o.budgetSeconds(0.05), 0.05);  // auto: the caller's default
}

TEST(PreplanOptions, BudgetIsAutoOrSecondsAndSearchAChoice) {
  PreplanOptions a;
  a.time_budget = 0.025;
  a.work_budget = 5000;
  a.search = PreplanOptions::Search::kExhaustive;
  a.motion = PreplanOptions::MotionTerm::kLateral;
  a.motion_norm = PreplanOptions::MotionNorm::kLength;
  a.visibility_term = PreplanOptions::VisibilityTerm::kMean;
  a.visibility_length = 0.45;
  mrpt::config::CConfigFileMemory saved;
  a.saveToConfigFile(saved, "preplanner");
  std::string text;
  saved.getContent(text);
  mrpt::config::CConfigFileMemory cfg(text);
  PreplanOptions b;
  loadOptionsStrict(b, cfg, "preplanner");
  EXPECT_DOUBLE_EQ(b.time_budget, 0.025);
  EXPECT_DOUBLE_EQ(b.budgetSeconds(0.1), 0.025);
  EXPECT_EQ(b.work_budget, 5000);
  EXPECT_EQ(b.search, PreplanOptions::Search::kExhaustive);
  EXPECT_EQ(b.motion, PreplanOptions::MotionTerm::kLateral);
  EXPECT_EQ(b.motion_norm, PreplanOptions::MotionNorm::kLength);
  EXPECT_EQ(b.visibility_term, PreplanOptions::VisibilityTerm::kMean);
  EXPECT_DOUBLE_EQ(b.visibility_length, 0.45);
  mrpt::config::CConfigFileMemory ini("[preplanner]\ntime_budget = auto\n");
  PreplanOptions c;
  loadOptionsStrict(c, ini, "preplanner");
  EXPECT_EQ(c.time_budget, PreplanOptions::kAutoBudget);
  mrpt::config::CConfigFileMemory none("[preplanner]\ntime_budget = 0\n");
  PreplanOptions d;
  loadOptionsStrict(d, none, "preplanner");
  EXPECT_DOUBLE_EQ(d.budgetSeconds(0.1), 0.0);  // 0: no budget, whatever the caller's default
}

TEST(PreplanOptions, SavedFileLoadsBackAndAnglesAreDegrees) {
  PreplanOptions a;
  a.w_v = 5.0;
  a.elevation_min = 30.0 * M_PI / 180;  // saved as 30.000000 (MRPT writes 6 decimals)
  a.cost = PreplanOptions::CostVariant::kReferenceCode;
  mrpt::config::CConfigFileMemory saved;
  a.saveToConfigFile(saved, "preplanner");
  std::string text;
  saved.getContent(text);
  mrpt::config::CConfigFileMemory cfg(text);  // as written to and read from a file
  EXPECT_DOUBLE_EQ(cfg.read_double("preplanner", "elevation_min", 0), 30.0);
  PreplanOptions b;
  loadOptionsStrict(b, cfg, "preplanner");
  EXPECT_DOUBLE_EQ(b.w_v, 5.0);
  EXPECT_NEAR(b.elevation_min, 30.0 * M_PI / 180, kAngleTol);
  EXPECT_EQ(b.cost, PreplanOptions::CostVariant::kReferenceCode);

  mrpt::config::CConfigFileMemory ini("[preplanner]\nelevation_max = 45\nN = 6\n");
  PreplanOptions c;
  loadOptionsStrict(c, ini, "preplanner");
  EXPECT_NEAR(c.elevation_max, M_PI / 4, kAngleTol);
  EXPECT_EQ(c.N, 6);
}

void expectRejected(const std::string& ini_text, const std::string& key) {
  mrpt::config::CConfigFileMemory ini(ini_text);
  PreplanOptions o;
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { loadOptionsStrict(o, ini, "preplanner"); },
                                                  {key, "[preplanner]"}))
      << ini_text;
}

TEST(PreplanOptions, ValidatorNamesTheBrokenRule) {
  expectRejected("[preplanner]\nr_c = 0.3\n", "r_c");    // r_c must be < r_safe
  expectRejected("[preplanner]\nd_u = 0.8\n", "d_u");    // d_u <= d_l
  expectRejected("[preplanner]\nd_des = 5\n", "d_des");  // outside [d_l, d_u]
  expectRejected("[preplanner]\ncost = fancy\n",
                 "cost = fancy: must be one of paper | reference_code | footage");
  expectRejected("[preplanner]\nw_c = -1\n", "w_c = -1: must be finite and >= 0");
  expectRejected("[preplanner]\nw_recovery = nan\n", "w_recovery = nan: must be finite and >= 0");
  expectRejected("[preplanner]\nw_m = -0.5\n", "w_m = -0.5: must be finite and >= 0");
  expectRejected("[preplanner]\nmotion_gate = -0.1\n",
                 "motion_gate = -0.1: must be finite and >= 0");
  expectRejected("[preplanner]\nw_travel = -1\n", "w_travel = -1: must be finite and >= 0");
  expectRejected("[preplanner]\ntravel_slack = nan\n",
                 "travel_slack = nan: must be finite and >= 0");
  expectRejected("[preplanner]\ntravel_turn = 200\n", "travel_turn = 200: must be in [0, 180 deg]");
  expectRejected("[preplanner]\npsi_integration = mc\n", "psi_integration");
  expectRejected("[preplanner]\nelevation_min = 80\n", "elevation_max");  // max must exceed min
  expectRejected("[preplanner]\nresolution = 0\n", "resolution");
  expectRejected("[preplanner]\nrelaxed_d_u = 3\n", "relaxed_d_u");
  expectRejected("[preplanner]\nw_vv = 3\n", "w_vv");  // unknown key
  expectRejected("[preplanner]\nmotion = sideways\n",
                 "motion = sideways: must be one of relative | lateral");
  expectRejected("[preplanner]\nmotion_norm = cubed\n",
                 "motion_norm = cubed: must be one of squared | length");
  expectRejected("[preplanner]\nvisibility_term = sum\n",
                 "visibility_term = sum: must be one of mean | integral");
  expectRejected("[preplanner]\nvisibility_length = 0\n",
                 "visibility_length = 0: must be finite and > 0");
  expectRejected("[preplanner]\nsearch = astar\n",
                 "search = astar: must be one of bounded | exhaustive");
  expectRejected("[preplanner]\ntime_budget = soon\n",
                 "time_budget = soon: must be auto or a number of seconds >= 0");
  expectRejected("[preplanner]\ntime_budget = -0.5\n", "time_budget = -0.5");
  expectRejected("[preplanner]\nwork_budget = -3\n", "work_budget = -3: must be >= 0");
  PreplanOptions o;
  o.r_c = 0.35;
  EXPECT_TRUE(test::throwsMentioning<ConfigError>([&] { o.validate("preplanner"); },
                                                  {"[preplanner] r_c = 0.35"}));
  EXPECT_NO_THROW(PreplanOptions{}.validate("preplanner"));
}

}  // namespace
}  // namespace cinechaser
