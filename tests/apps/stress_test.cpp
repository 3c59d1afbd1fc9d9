// The CI version of the stress run: 20 seeded random dense worlds, each with a random
// target route through 3 random via-points (scripts/stress runs 200 with 4), through the
// closed-loop simulator. No run may collide, replan failures stay rare and each one is absorbed
// by a fallback; every figure the full run reports is present.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <sys/wait.h>

namespace {

constexpr int kWorlds = 20;
constexpr int kViaPoints = 3;
// [-] most replans that may fail. Measured on these seeds: 8 of 5,360 (0.15 %, every one
// absorbed by keeping the last plan; the same on every run, the budgets being
// machine-independent); scripts/stress 200 measured 0.04 % (doc/reliability.md).
constexpr double kMaxReplanFailureShare = 0.005;

TEST(Stress, TwentyRandomDenseWorldsWithoutCollision) {
  const std::string app = std::string(CINECHASER_BINARY_DIR) + "/apps/stress/cinechaser_stress";
  ASSERT_TRUE(std::filesystem::exists(app)) << app;
  const std::string dir = ::testing::TempDir() + "/stress_ci";
  const std::string json = dir + "/stress.json", log = dir + "/stress.log";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string cmd = app + " --worlds " + std::to_string(kWorlds) + " --via-points " +
                          std::to_string(kViaPoints) + " --planner " +
                          std::string(CINECHASER_SOURCE_DIR) + "/config/planner.ini --dir " + dir +
                          " --json " + json + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::stringstream out, js;
  out << std::ifstream(log).rdbuf();
  ASSERT_TRUE(WIFEXITED(status)) << out.str();
  EXPECT_EQ(WEXITSTATUS(status), 0) << out.str();
  js << std::ifstream(json).rdbuf();
  const std::string text = js.str();
  auto number = [&](const std::string& key) {
    std::smatch m;
    const std::regex re("\"" + key + "\": (-?[0-9.eE+-]+)");
    EXPECT_TRUE(std::regex_search(text, m, re)) << key << " missing in " << json;
    return m.empty() ? -1.0 : std::stod(m[1]);
  };
  EXPECT_EQ(number("worlds"), kWorlds);
  EXPECT_EQ(number("collisions"), 0) << out.str();
  EXPECT_EQ(number("worlds_with_collisions"), 0);
  const double replans = number("replans"), failures = number("replan_failures");
  EXPECT_GT(replans, kWorlds * 50);
  EXPECT_GE(failures, 0);
  EXPECT_LE(failures, kMaxReplanFailureShare * replans) << out.str();
  EXPECT_GT(number("worst_replan_ms"), 0);
  // Every world kept a positive clearance.
  const std::regex per(
      "\\{\"seed\": ([0-9]+), \"collisions\": ([0-9]+), \"min_clearance_m\": (-?[0-9.eE+-]+)");
  int worlds = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), per); it != std::sregex_iterator();
       ++it, ++worlds)
    EXPECT_GT(std::stod((*it)[3]), 0.0) << "seed " << (*it)[1];
  EXPECT_EQ(worlds, kWorlds);
  // Per world: its failed replans add up to the total, and each one met a fallback.
  const std::regex per_replans("\"replan_failures\": ([0-9]+), \"fallbacks\": ([0-9]+)");
  double failures_per_world = 0;
  int counted = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), per_replans);
       it != std::sregex_iterator(); ++it, ++counted) {
    failures_per_world += std::stod((*it)[1]);
    EXPECT_LE(std::stoi((*it)[1]), std::stoi((*it)[2])) << "a failed replan without a fallback";
  }
  EXPECT_EQ(counted, kWorlds);
  EXPECT_EQ(failures_per_world, failures);
  // The distributions are reported.
  for (const char* k : {"occlusion_ratio", "in_frame_fraction", "mean_visibility_m", "replan_ms",
                        "fallbacks", "map_update_ms", "map_cycle_cpu_ms"})
    EXPECT_NE(text.find(std::string("\"") + k + "\": {"), std::string::npos) << k;
}

}  // namespace
