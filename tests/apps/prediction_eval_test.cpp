// prediction_eval on a truncated rawlog: the SENA dataset cut to 60 % is rejected with a
// non-zero exit and one message naming the file and the entry where it broke (nothing else
// is printed, and no table).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

const std::string kApp =
    std::string(CINECHASER_BINARY_DIR) + "/apps/prediction_eval/prediction_eval";
const char* kSenaRawlog =
    "/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog";

TEST(PredictionEvalApp, TruncatedRawlogExitsNonZeroNamingTheEntry) {
  if (!fs::exists(kSenaRawlog)) GTEST_SKIP() << "mrpt-common is not installed: no " << kSenaRawlog;
  ASSERT_TRUE(fs::exists(kApp)) << kApp;
  const fs::path dir =
      fs::path(::testing::TempDir()) / ("prediction_eval_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(kSenaRawlog, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = (dir / "sena_60.rawlog").string();
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 6 / 10);
  const std::string log = (dir / "out.log").string();
  const int status = std::system((kApp + " --rawlog " + cut + " > " + log + " 2>&1").c_str());
  std::stringstream ss;
  ss << std::ifstream(log).rdbuf();
  const std::string out = ss.str();
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_NE(WEXITSTATUS(status), 0) << out;
  const std::string prefix = "prediction_eval: '" + cut + "', entry ";
  EXPECT_EQ(out.rfind(prefix, 0), 0u) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << "one line expected:\n" << out;
  fs::remove_all(dir);
}

}  // namespace
