#include <cinechaser/smoothing/SmootherOptions.h>
#include <gtest/gtest.h>
#include <mrpt/config/CConfigFileMemory.h>

#include <cmath>

#include "ErrorMessages.h"

namespace cinechaser {
namespace {

constexpr double kIniDigitsTol = 1e-7;  // MRPT writes doubles with ~8 significant digits

TEST(SmootherOptions, PaperDefaults) {
  const SmootherOptions o;
  EXPECT_EQ(o.K, 6);
  EXPECT_DOUBLE_EQ(o.lambda, 0.5);
  EXPECT_FALSE(o.jerk_continuity);
  EXPECT_NO_THROW(o.validate("smoother"));
}

TEST(SmootherOptions, LoadsIniWithDegrees) {
  mrpt::config::CConfigFileMemory cfg(
      "[smoother]\nK = 7\nlambda = 2.0\njerk_continuity = true\nmax_yaw_rate = 45\n"
      "limit_policy = report\nmethod = augmented_lagrangian\n");
  SmootherOptions o;
  loadOptionsStrict(o, cfg, "smoother");
  EXPECT_EQ(o.K, 7);
  EXPECT_DOUBLE_EQ(o.lambda, 2.0);
  EXPECT_TRUE(o.jerk_continuity);
  EXPECT_NEAR(o.max_yaw_rate, M_PI / 4, 1e-12);
  EXPECT_EQ(o.limit_policy, SmootherOptions::LimitPolicy::kReport);
  EXPECT_EQ(o.method, SmootherOptions::Method::kAugmentedLagrangian);
}

TEST(SmootherOptions, SaveLoadRoundTrip) {
  SmootherOptions a;
  a.K = 8;
  a.max_speed = 2.5;
  a.max_yaw_rate = 0.7;
  a.limit_policy = SmootherOptions::LimitPolicy::kReport;
  mrpt::config::CConfigFileMemory saved;
  a.saveToConfigFile(saved, "smoother");
  // MRPT's in-memory write() pads the keys; parse the text back as a file would be.
  const mrpt::config::CConfigFileMemory cfg(saved.getContent());
  SmootherOptions b;
  loadOptionsStrict(b, cfg, "smoother");
  EXPECT_EQ(b.K, 8);
  EXPECT_DOUBLE_EQ(b.max_speed, 2.5);
  EXPECT_NEAR(b.max_yaw_rate, 0.7, kIniDigitsTol);
  EXPECT_EQ(b.limit_policy, SmootherOptions::LimitPolicy::kReport);
}

TEST(SmootherOptions, RejectsBadValuesAndUnknownKeys) {
  const char* bad[] = {
      "K = 3",          "lambda = -1",          "max_speed = 0",    "limit_policy = x",
      "method = ipopt", "max_time_scale = 0.5", "max_yaw_rate = 0", "equality_tolerance = 1e-3",
      "r_c = 0.2"};
  for (const char* line : bad) {
    mrpt::config::CConfigFileMemory cfg(std::string("[smoother]\n") + line + "\n");
    SmootherOptions o;
    EXPECT_THROW(loadOptionsStrict(o, cfg, "smoother"), ConfigError) << line;
  }
  mrpt::config::CConfigFileMemory cfg("[smoother]\nK = 3\n");
  SmootherOptions o;
  EXPECT_EQ(test::errorText<ConfigError>([&] { loadOptionsStrict(o, cfg, "smoother"); }),
            "[smoother] K = 3: must be in [4, 15]");
}

}  // namespace
}  // namespace cinechaser
