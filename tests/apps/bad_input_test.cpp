// Bad input at every door of the cinechaser app: each damaged or malformed file gets
// a clear error naming the file and the problem, a non-zero exit, and no output folder.
// A SIGINT/SIGTERM during a run stops it with a message, a non-zero exit and no partial output.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "SignalWait.h"

namespace {

namespace fs = std::filesystem;

const std::string kApp = std::string(CINECHASER_BINARY_DIR) + "/apps/cinechaser/cinechaser";
const std::string kSource = CINECHASER_SOURCE_DIR;

struct AppRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Killed (exit code 137) after `timeout_s`: a hang fails the test instead of blocking ctest.
AppRun runApp(const std::string& args, int timeout_s = 300) {
  const std::string log =
      ::testing::TempDir() + "/bad_input_app_" + std::to_string(::getpid()) + ".log";
  const int status = std::system(("timeout -s KILL " + std::to_string(timeout_s) + " " + kApp +
                                  " " + args + " > " + log + " 2>&1")
                                     .c_str());
  AppRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(log);
  std::stringstream ss;
  ss << f.rdbuf();
  r.output = ss.str();
  return r;
}

// Lexically normal: MRPT's INI parser takes "//" in a value for the start of a comment.
// One folder per process: ctest runs the tests of this file in parallel processes.
std::string dir() {
  const std::string d = fs::path(::testing::TempDir() + "/bad_input_" + std::to_string(::getpid()))
                            .lexically_normal()
                            .string();
  fs::create_directories(d);
  return d;
}

std::string write(const std::string& name, const std::string& bytes) {
  const std::string p = dir() + "/" + name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// The planner defaults on a small world (fast to load): [include] and [world] sections.
std::string smallWorldBase() {
  const std::string world =
      write("small_world.ini",
            "[bounds]\nmin = -4 -4 -0.2\nmax = 4 4 4\n[ground]\ntype = ground\nz = 0\n"
            "thickness = 0.2\nmin = -4 -4\nmax = 4 4\n[b]\ntype = box\ncenter = 2 2\n"
            "size = 1 1\nheight = 2\n");
  return "[include]\nfiles = " + kSource +
         "/config/planner.ini\n[world]\nsource = primitives\npath = " + world + "\n";
}

/// A scenario on the small world whose target comes from `target_file` (type csv/rawlog).
std::string scenarioWithTarget(const std::string& name, const std::string& type,
                               const std::string& target_file) {
  return write(name + ".ini", smallWorldBase() + "[target]\ntype = " + type +
                                  "\nfile = " + target_file + "\nvia_points = 1 0 0.3\n");
}

/// The app rejects `ini` with a non-zero exit, a message containing every `parts`, and no output.
void expectRejected(const std::string& ini, const std::vector<std::string>& parts,
                    int timeout_s = 300) {
  const std::string out = dir() + "/out_" + fs::path(ini).stem().string();
  fs::remove_all(out);
  const AppRun r = runApp(ini + " --output-dir " + out + " -q", timeout_s);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cinechaser: error: "), std::string::npos) << r.output;
  for (const auto& p : parts)
    EXPECT_NE(r.output.find(p), std::string::npos) << "missing '" << p << "' in: " << r.output;
  EXPECT_FALSE(fs::exists(out)) << "an output folder was written for a rejected input";
}

TEST(BadInput, AppBinaryExists) { ASSERT_TRUE(fs::exists(kApp)) << kApp; }

TEST(BadInput, IniWithDuplicateSectionOrKeyTypo) {
  const std::string base = smallWorldBase();
  expectRejected(
      write("dup_section.ini",
            base + "[target]\nspeed = 0.5\n[simulation]\ndt = 0.05\n[target]\nspeed = 1\n"),
      {"dup_section.ini:", "duplicate section [target]"});
  expectRejected(write("dup_key.ini", base + "[target]\nspeed = 0.5\nspeed = 1\n"),
                 {"duplicate key 'speed'"});
  expectRejected(write("key_typo.ini", base + "[preplanner]\nw_vv = 5\n"),
                 {"[preplanner]", "w_vv"});
  expectRejected(write("section_typo.ini", base + "[smoothr]\nK = 6\n"),
                 {"unknown section [smoothr]"});
}

TEST(BadInput, CsvMissingColumnTextInNumberUnsortedTimes) {
  expectRejected(scenarioWithTarget("csv_col", "csv", write("no_z.csv", "t,x,y\n0,0,0\n1,1,0\n")),
                 {"no_z.csv", "z"});
  expectRejected(
      scenarioWithTarget("csv_text", "csv", write("text.csv", "t,x,y,z\n0,0,0,0.3\n1,one,0,0.3\n")),
      {"text.csv", "line 3"});
  expectRejected(
      scenarioWithTarget("csv_order", "csv",
                         write("unsorted.csv", "t,x,y,z\n0,0,0,0.3\n2,1,0,0.3\n1,2,0,0.3\n")),
      {"unsorted.csv", "line 4"});
  expectRejected(scenarioWithTarget("csv_empty", "csv", write("header_only.csv", "t,x,y,z\n")),
                 {"header_only.csv"});
}

TEST(BadInput, TruncatedRawlogAndWrongClass) {
  const std::string good = read(kSource + "/fuzz/corpus/rawlog/poses.rawlog");
  ASSERT_GT(good.size(), 200u);
  // The intact file loads (its three poses), so the failures below are the damage's.
  {
    const std::string ini = scenarioWithTarget("rawlog_ok", "rawlog", write("poses.rawlog", good));
    const AppRun r =
        runApp(ini + " --output-dir " + dir() + "/out_ok -q --set simulation.duration=0.5");
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  expectRejected(scenarioWithTarget("rawlog_cut", "rawlog",
                                    write("cut.rawlog", good.substr(0, good.size() / 2))),
                 {"cut.rawlog", "entry"});
  std::string wrong = good;
  const auto at = wrong.find("CObservationRobotPose");
  ASSERT_NE(at, std::string::npos);
  wrong.replace(at, 21, "CObservationRobotPosX");
  expectRejected(scenarioWithTarget("rawlog_class", "rawlog", write("wrong_class.rawlog", wrong)),
                 {"wrong_class.rawlog", "entry 0"});
}

TEST(BadInput, OctomapWithBadHeader) {
  const std::string bt = read(kSource + "/fuzz/corpus/octomap/small.bt");
  ASSERT_FALSE(bt.empty());
  std::string bad = bt;
  bad.replace(bad.find("OcTree"), 6, "OcTreX");
  const std::string map = write("bad_header.bt", bad);
  const std::string ini = write("bt.ini", "[include]\nfiles = " + kSource +
                                              "/config/planner.ini\n[world]\nsource = "
                                              "octomap\npath = " +
                                              map + "\n[target]\nwaypoints = 0 0 0.3; 1 0 0.3\n");
  expectRejected(ini, {"bad_header.bt"});
  expectRejected(
      write("bt_missing.ini",
            "[world]\nsource = octomap\npath = nowhere.bt\n[target]\nwaypoints = 0 0 0; 1 0 0\n"),
      {"nowhere.bt"});
}

// Hostile input: names that would leave the output folder, numbers that would be truncated,
// grids and runs too large for the machine, coordinates that hang the planner.

TEST(HostileInput, RunNamesThatLeaveTheOutputFolderAreRefusedAndDeleteNothing) {
  const std::string parent = dir() + "/names_parent";
  fs::create_directories(parent + "/victim");
  std::ofstream(parent + "/keep.txt") << "keep";
  std::ofstream(parent + "/victim/keep.txt") << "keep";
  const std::string base = smallWorldBase() + "[target]\nwaypoints = 0 0 0.3; 1 0 0.3\n";
  for (const std::string& name :
       std::vector<std::string>{"..", ".", parent + "/victim", "a/b", "../victim"}) {
    const std::string ini = write("bad_name.ini", base + "[scenario]\nname = " + name + "\n");
    const AppRun r = runApp(ini + " --output-dir " + parent + "/out -q");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("[scenario] name = " + name + ":"), std::string::npos) << r.output;
  }
  const std::string scenario = write("labelled.ini", base);
  const std::string suite =
      write("bad_labels.ini", "[suite]\nscenarios = " + scenario + "\nlabels = ../../victim\n");
  const AppRun r = runApp(suite + " --output-dir " + parent + "/out/deeper -q");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("[suite] labels = ../../victim"), std::string::npos) << r.output;
  EXPECT_EQ(read(parent + "/keep.txt"), "keep");
  EXPECT_EQ(read(parent + "/victim/keep.txt"), "keep");
  EXPECT_FALSE(fs::exists(parent + "/out"));
}

TEST(HostileInput, NumericScenarioFileNamesRun) {
  const std::string base = smallWorldBase() + "[target]\nwaypoints = 0 0 0.3; 1 0 0.3\n";
  for (const std::string stem : {"1", "2024", "nan"}) {
    const std::string ini = write(stem + ".ini", base);
    const std::string out = dir() + "/out_numeric";
    const AppRun r = runApp(ini + " --output-dir " + out + " -q --set simulation.duration=0.5");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(out + "/" + stem + "/metrics.json")) << r.output;
    const std::string named = write(stem + ".ini", base + "[scenario]\nname = chase\n");
    const AppRun n = runApp(named + " --output-dir " + out + " -q --set simulation.duration=0.5");
    EXPECT_EQ(n.exit_code, 0) << n.output;
    EXPECT_TRUE(fs::exists(out + "/chase/metrics.json")) << n.output;
  }
}

TEST(HostileInput, IntegerKeysRefuseFractionsExponentsAndOverflow) {
  const std::string base = smallWorldBase() + "[target]\nwaypoints = 0 0 0.3; 1 0 0.3\n";
  expectRejected(write("n_frac.ini", base + "[preplanner]\nN = 4.5\n"),
                 {"[preplanner] N = 4.5: expected an integer"});
  expectRejected(write("seed_exp.ini", base + "[simulation]\nseed = 1e30\n"),
                 {"[simulation] seed = 1e30: expected an integer"});
  expectRejected(write("seed_frac.ini", base + "[simulation]\nseed = 1.9\n"),
                 {"[simulation] seed = 1.9: expected an integer"});
  expectRejected(write("n_big.ini", base + "[preplanner]\nN = 99999999999999999999\n"),
                 {"[preplanner] N = 99999999999999999999: out of the range"});
}

TEST(HostileInput, GridsBeyondTheMemoryBudgetAreRefusedNamingTheKeyAndSize) {
  const std::string base = smallWorldBase() + "[target]\nwaypoints = 0 0 0.3; 1 0 0.3\n";
  expectRejected(write("huge_box.ini", base + "[world.collision]\nregion = box\nregion_min = -1e9 "
                                              "-1e9 0\nregion_max = 1e9 1e9 4\n"),
                 {"[world.collision]", "cells", "GB"}, 60);
  expectRejected(write("budget.ini", base + "[world.visibility]\nresolution = 0.01\n"
                                            "max_memory_gb = 0.1\n"),
                 {"[world.visibility]", "max_memory_gb = 0.1", "800 x 800 x 450", "GB"}, 60);
  std::string bt = read(kSource + "/fuzz/corpus/octomap/small.bt");
  ASSERT_NE(bt.find("res 0.2\n"), std::string::npos);
  bt.replace(bt.find("res 0.2\n"), 8, "res 1e7\n");
  const std::string map = write("huge_res.bt", bt);
  expectRejected(
      write("huge_res.ini", "[include]\nfiles = " + kSource +
                                "/config/planner.ini\n[world]\nsource = octomap\npath = " + map +
                                "\n[target]\nwaypoints = 0 0 0.3; 1 0 0.3\n"),
      {"huge_res.bt", "GB"}, 60);
  expectRejected(write("horizon.ini", base + "[prediction]\nhorizon = 1e9\n"),
                 {"[prediction] horizon = 1e+09: must be <= 60 s"}, 60);
}

TEST(HostileInput, FarCoordinatesAndEndlessRunsAreRefusedQuickly) {
  expectRejected(
      scenarioWithTarget("far_csv", "csv", write("far.csv", "t,x,y,z\n0,0,0,0.3\n1,1e200,0,0.3\n")),
      {"far.csv", "point 2", "outside the map"}, 60);
  expectRejected(scenarioWithTarget("long_csv", "csv",
                                    write("long.csv", "t,x,y,z\n0,0,0,0.3\n1000000,1,0,0.3\n")),
                 {"[simulation] max_duration = 14400", "1e+06 s"}, 60);
}

TEST(HostileInput, SigtermDuringALongLoadStopsWithinTwoSeconds) {
  // Fine grids take several seconds to rasterise and to get their distance fields, during
  // which no progress callback runs.
  const std::string ini =
      write("slow_load.ini", smallWorldBase() +
                                 "[target]\nwaypoints = 0 0 0.3; 1 0 0.3\n[world.collision]\n"
                                 "resolution = 0.02\n[world.visibility]\nresolution = 0.02\n");
  const std::string out = dir() + "/out_slow_load";
  const std::string log = dir() + "/slow_load.log";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd =
        "exec " + kApp + " " + ini + " --output-dir " + out + " -q > " + log + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  cinechaser::test::waitUntilCatches(pid, SIGTERM);  // start-up can be slow on a loaded machine
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  kill(pid, SIGTERM);
  const auto sent = std::chrono::steady_clock::now();
  int status = 0;
  waitpid(pid, &status, 0);
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  EXPECT_LT(took, 2.5) << read(log);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGTERM) << read(log);
  EXPECT_NE(read(log).find("interrupted by SIGTERM"), std::string::npos) << read(log);
  EXPECT_FALSE(fs::exists(out + "/slow_load"));
}

/// Sends `sig` to a run of the eight-run suite after `delay` and returns its exit code and output.
AppRun interrupted(int sig, double delay, const std::string& out) {
  const std::string log = ::testing::TempDir() + "/signal_app.log";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + kApp + " " + kSource +
                            "/share/scenarios/table1/suite.ini --output-dir " + out + " -q > " +
                            log + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  cinechaser::test::waitUntilCatches(pid, sig);
  std::this_thread::sleep_for(std::chrono::duration<double>(delay));
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  AppRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = read(log);
  return r;
}

/// A short scripted chase on the small world, with `extra` appended (e.g. a [simulation] key).
std::string shortChase(const std::string& name, const std::string& waypoints,
                       const std::string& simulation_extra = "") {
  return write(name + ".ini", smallWorldBase() + "[scenario]\nname = " + name +
                                  "\n[target]\ntype = scripted\nwaypoints = " + waypoints +
                                  "\nspeed = 0.6\n[simulation]\ntail = 1\n" + simulation_extra);
}

/// Runs `ini` and checks the printed verdict, metrics.json's verdict and the exit status.
void expectVerdict(const std::string& ini, const std::string& verdict, int exit_code) {
  const std::string out = dir() + "/out_" + fs::path(ini).stem().string();
  fs::remove_all(out);
  const AppRun r = runApp(ini + " --output-dir " + out + " -q");
  EXPECT_EQ(r.exit_code, exit_code) << r.output;
  EXPECT_NE(r.output.find("verdict: " + verdict), std::string::npos) << r.output;
  const std::string json = read(out + "/" + fs::path(ini).stem().string() + "/metrics.json");
  EXPECT_NE(json.find("\"verdict\": \"" + verdict + "\""), std::string::npos) << json;
  if (exit_code != 0) {
    EXPECT_NE(r.output.find("run(s) failed (verdict failed)"), std::string::npos) << r.output;
  }
}

constexpr const char* kInsideRoute = "-2.5 -2.5 0.3; 0 -2.5 0.3; 0 0 0.3";

TEST(RunVerdict, NormalShortRunIsOk) {
  expectVerdict(shortChase("verdict_ok", kInsideRoute), "ok", 0);
}

TEST(RunVerdict, ChaserStartOutsideTheMapFails) {
  expectVerdict(shortChase("verdict_start_outside", kInsideRoute, "chaser_start = 30 30 2\n"),
                "failed", 3);
}

TEST(RunVerdict, ChaserStartInAWallIsRefusedBeforeTheRun) {
  expectRejected(shortChase("verdict_start_in_wall", kInsideRoute, "chaser_start = 2 2 1\n"),
                 {"[simulation] chaser_start = 2 2 1", "inside an obstacle", "give a free point"});
}

TEST(RunVerdict, TargetPathMostlyOutsideTheMapIsRefusedBeforeTheRun) {
  expectRejected(shortChase("verdict_target_leaves", "-2.5 -2.5 0.3; -6 -2.5 0.3; -20 -2.5 0.3"),
                 {"the target's frame disagrees with the map", "outside the map's bounds",
                  "[target] waypoints"});
}

TEST(RunVerdict, TargetPathBrieflyLeavingTheMapIsAWarningThatDegradesTheVerdict) {
  const std::string ini = shortChase("verdict_target_brief", "-3 -2.5 0.3; 4.6 -2.5 0.3");
  const std::string out = dir() + "/out_verdict_target_brief";
  fs::remove_all(out);
  const AppRun r = runApp(ini + " --output-dir " + out + " -q");
  EXPECT_NE(r.output.find("warning: the target's path lies outside the map's bounds"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("warning before the run: the target's path lies outside"),
            std::string::npos)
      << r.output;
  const std::string json = read(out + "/verdict_target_brief/metrics.json");
  EXPECT_EQ(json.find("\"verdict\": \"ok\""), std::string::npos) << json;
  EXPECT_NE(json.find("warning before the run"), std::string::npos) << json;
  const std::string csv = read(out + "/verdict_target_brief/metrics.csv");
  EXPECT_EQ(csv.rfind("run,verdict,verdict_reasons,", 0), 0u) << csv;
  EXPECT_NE(csv.find("warning before the run"), std::string::npos) << csv;
}

TEST(RunVerdict, ASuiteReportsEachRunAndExitsNonZeroWhenOneFailed) {
  shortChase("suite_ok", kInsideRoute);
  shortChase("suite_failed", kInsideRoute, "chaser_start = 30 30 2\n");
  const std::string suite = write("verdict_suite.ini",
                                  "[suite]\nscenarios = suite_ok.ini suite_failed.ini\n"
                                  "labels = good bad\n");
  const std::string out = dir() + "/out_verdict_suite";
  fs::remove_all(out);
  const AppRun r = runApp(suite + " --output-dir " + out + " -q");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  // One verdict line per run, in order, then the summary's verdict row and the failed run named.
  const auto first = r.output.find("verdict: ok");
  const auto second = r.output.find("verdict: failed");
  EXPECT_NE(first, std::string::npos) << r.output;
  EXPECT_NE(second, std::string::npos) << r.output;
  EXPECT_LT(first, second) << r.output;
  EXPECT_NE(r.output.find("| verdict | ok | failed |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 of 2 run(s) failed (verdict failed): bad"), std::string::npos)
      << r.output;
  EXPECT_NE(read(out + "/summary.csv").find("verdict,ok,failed"), std::string::npos)
      << read(out + "/summary.csv");
  EXPECT_NE(read(out + "/good/metrics.csv").find(",ok,"), std::string::npos);
  EXPECT_NE(read(out + "/bad/metrics.csv").find(",failed,"), std::string::npos);
}

TEST(Interrupt, SigintAndSigtermLeaveCompleteOutputsOrNoneAndSaySo) {
  constexpr double kDelay = 4.0;  // [s] into the first run of the suite (each run takes longer)
  for (const int sig : {SIGINT, SIGTERM}) {
    const std::string out = dir() + "/interrupted_" + std::to_string(sig);
    fs::remove_all(out);
    const AppRun r = interrupted(sig, kDelay, out);
    EXPECT_EQ(r.exit_code, 128 + sig) << r.output;
    EXPECT_NE(r.output.find(sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("left no output"), std::string::npos) << r.output;
    // Either nothing, or only complete run folders (each with its metrics), no temporary folder.
    if (fs::exists(out))
      for (const auto& e : fs::directory_iterator(out)) {
        EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
        if (e.is_directory()) {
          EXPECT_TRUE(fs::exists(e.path() / "metrics.json")) << e.path();
        }
      }
  }
}

}  // namespace
