// SIGTERM and SIGINT end cinechaser_playback and prediction_eval promptly, with a message, the
// exit status 128 + signal and no partial output (StopSignal, shared with the cinechaser app).
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "SignalWait.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kBin = CINECHASER_BINARY_DIR;
const std::string kPlayback = kBin + "/apps/cinechaser_playback/cinechaser_playback";
const std::string kPredictionEval = kBin + "/apps/prediction_eval/prediction_eval";
const std::string kSena =
    "/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog";
constexpr double kPromptS = 2.5;  // [s] the watchdog's grace (1.5 s) plus margin

std::string dir() {
  const std::string d = fs::path(::testing::TempDir() + "/interrupt_" + std::to_string(::getpid()))
                            .lexically_normal()
                            .string();
  fs::create_directories(d);
  return d;
}

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Stopped {
  bool exited = false;  ///< ended by exit(), not killed by the signal
  int exit_code = -1;
  double seconds = 0;  ///< [s] from the signal to the end
  std::string output;
};

/// Starts `cmd` (stdout and stderr to `log`); once it catches `sig`, waits until the log
/// contains `ready` (or `ready_s` more seconds when `ready` is empty), sends `sig` and waits
/// for the end (killed after 120 s: a hang fails the test instead of blocking ctest).
Stopped stopAfter(const std::string& cmd, const std::string& log, const std::string& ready,
                  double ready_s, int sig) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string sh = "exec " + cmd + " > '" + log + "' 2>&1";
    ::execl("/bin/sh", "sh", "-c", sh.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto start = Clock::now();
  const auto waited = [&] { return Clock::now() - start > std::chrono::seconds(300); };
  cinechaser::test::waitUntilCatches(pid, sig);
  if (ready.empty()) {
    std::this_thread::sleep_for(std::chrono::duration<double>(ready_s));
  } else {
    while (read(log).find(ready) == std::string::npos && !waited())
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, sig);
  const auto sent = Clock::now();
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (Clock::now() - sent > std::chrono::seconds(120)) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  Stopped s;
  s.seconds = std::chrono::duration<double>(Clock::now() - sent).count();
  s.exited = WIFEXITED(status);
  s.exit_code = s.exited ? WEXITSTATUS(status) : -1;
  s.output = read(log);
  return s;
}

bool haveSena() { return fs::exists(kSena); }

// While the SENA sequence loads (rawlog, scan matching, map; seconds): the watchdog stops it.
TEST(Interrupt, PlaybackSigtermWhileLoadingEndsPromptlyWithNoOutput) {
  if (!haveSena()) GTEST_SKIP() << "mrpt-common is not installed: no " << kSena;
  const std::string out = dir() + "/out_loading";
  const Stopped s = stopAfter(kPlayback + " " + CINECHASER_SHARE_DIR + "/playback/batch.ini" +
                                  " --output-dir " + out + " -q",
                              dir() + "/loading.log", "", 0.3, SIGTERM);
  ASSERT_TRUE(s.exited) << "killed by the signal, no handler:\n" << s.output;
  EXPECT_EQ(s.exit_code, 128 + SIGTERM) << s.output;
  EXPECT_LT(s.seconds, kPromptS) << s.output;
  EXPECT_NE(s.output.find("cinechaser_playback: interrupted by SIGTERM: stopped while loading or "
                          "replaying a run, so it left no output; 0 of 2 run(s) completed"),
            std::string::npos)
      << s.output;
  EXPECT_FALSE(fs::exists(out + "/SENA")) << s.output;
  EXPECT_FALSE(fs::exists(out + "/summary.md")) << s.output;
}

// During the replay (after the start-up line): the progress callback stops it.
TEST(Interrupt, PlaybackSigintDuringTheReplayStopsInTheLoopWithNoOutput) {
  if (!haveSena()) GTEST_SKIP() << "mrpt-common is not installed: no " << kSena;
  const std::string out = dir() + "/out_replay";
  const Stopped s = stopAfter(kPlayback + " " + CINECHASER_SHARE_DIR + "/playback/batch.ini" +
                                  " --output-dir " + out + " -q",
                              dir() + "/replay.log", "start-up:", 0, SIGINT);
  ASSERT_TRUE(s.exited) << "killed by the signal, no handler:\n" << s.output;
  EXPECT_EQ(s.exit_code, 128 + SIGINT) << s.output;
  EXPECT_LT(s.seconds, kPromptS) << s.output;
  EXPECT_NE(s.output.find("cinechaser_playback: interrupted by SIGINT: run 'SENA' stopped before "
                          "writing, so it left no output; 0 of 2 run(s) completed with complete "
                          "outputs in " +
                          out + "/ (no summary table written)"),
            std::string::npos)
      << s.output;
  EXPECT_FALSE(fs::exists(out + "/SENA")) << s.output;
  EXPECT_FALSE(fs::exists(out + "/summary.md")) << s.output;
  if (fs::exists(out)) {  // no temporary folder left either
    for (const auto& e : fs::directory_iterator(out)) ADD_FAILURE() << "left " << e.path();
  }
}

TEST(Interrupt, PredictionEvalSigtermEndsPromptlyWithNoOutput) {
  if (!haveSena()) GTEST_SKIP() << "mrpt-common is not installed: no " << kSena;
  const std::string csv = dir() + "/table.csv";
  const Stopped s =
      stopAfter(kPredictionEval + " --csv " + csv, dir() + "/eval.log", "", 0.5, SIGTERM);
  ASSERT_TRUE(s.exited) << "killed by the signal, no handler:\n" << s.output;
  EXPECT_EQ(s.exit_code, 128 + SIGTERM) << s.output;
  EXPECT_LT(s.seconds, kPromptS) << s.output;
  EXPECT_NE(s.output.find("prediction_eval: interrupted by SIGTERM: stopped before writing, so it "
                          "left no output"),
            std::string::npos)
      << s.output;
  EXPECT_FALSE(fs::exists(csv));
}

}  // namespace
