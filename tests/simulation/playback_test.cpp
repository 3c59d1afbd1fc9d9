// Rawlog playback: rawlogs written here in both formats replay with the expected
// observations and plans; odometry, bearing-range and robot-pose sources give the true target;
// truncated rawlogs fail naming the entry; the floor planner keeps out of walls; the shipped
// SENA sequence replays with no collision.
#include <cinechaser/io/InputFileError.h>
#include <cinechaser/io/RawlogReader.h>
#include <cinechaser/report/ChaseRun.h>
#include <cinechaser/report/RunOutputFolder.h>
#include <cinechaser/report/RunScene.h>
#include <cinechaser/simulation/PlaybackFloorPath.h>
#include <gtest/gtest.h>
#include <mrpt/system/os.h>

#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservationBearingRange.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/serialization/CArchive.h>
#include <filesystem>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>

#include "ErrorMessages.h"

using namespace cinechaser;
namespace fs = std::filesystem;

namespace {

constexpr double kTol = 1e-6;       // [m] exact geometry (float-free paths)
constexpr double kPoseTol = 1e-3;   // [m] positions through MRPT's float measurements
constexpr double kObsPeriod = 0.2;  // [s] 5 Hz observations
constexpr int kObservations = 46;   // 9 s of motion
constexpr double kSpeed = 0.6;      // [m/s]
constexpr double kEpoch = 1.6e9;    // [s] stamp of the first observation

/// The true target: along y = -2 from x = -2.7 at kSpeed, heading +x, z = 0.
mrpt::math::TPoint3D truth(int k) { return {-2.7 + kSpeed * kObsPeriod * k, -2.0, 0.0}; }
Timestamp stampOf(int k) { return timestampFromSeconds(kEpoch + kObsPeriod * k); }

class PlaybackTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("cinechaser_playback_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A room with a pillar north of the target's line.
    std::ofstream(dir_ / "room.ini")
        << "[bounds]\nmin = -6 -6 0\nmax = 6 6 4\n"
           "[pillar]\ntype = box\ncenter = 0 0.4\nsize = 1.2 1.2\nheight = 3\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A playback INI over `rawlog` with the planner defaults and the room.
  std::string writeIni(const std::string& rawlog, const std::string& target_section,
                       const std::string& extra = "") {
    const std::string path = (dir_ / "playback.ini").string();
    std::ofstream(path)
        << "[include]\nfiles = " << CINECHASER_SOURCE_DIR << "/config/planner.ini\n"
        << "[playback]\nname = small\nrawlog = " << rawlog << "\ntail = 1.0\n"
        << "via_points = 2.7 -2 0.3\nevaluate_prediction = false\n"
        << "[playback.target]\n"
        << target_section << "\nz_offset = 0.3\n"
        << "[playback.map]\nsource = world\n"
        << "[world]\nsource = primitives\npath = room.ini\n"
        << "[world.collision]\nresolution = 0.2\n[world.visibility]\nresolution = 0.2\n"
        << extra;
    return path;
  }

  fs::path dir_;
};

template <typename Archive>
void writeRobotPose(Archive& ar, int k, const std::string& label,
                    mrpt::obs::CSensoryFrame* frame = nullptr,
                    const mrpt::math::TPoint3D& shift = {0, 0, 0}) {
  auto o = mrpt::obs::CObservationRobotPose::Create();
  o->sensorLabel = label;
  o->timestamp = stampOf(k);
  const auto p = truth(k) + shift;
  o->pose.mean = mrpt::poses::CPose3D(p.x, p.y, p.z, 0, 0, 0);
  if (frame)
    frame->insert(o);
  else
    ar << *o;
}

/// Observations format: the target's CObservationRobotPose (label "target", its truth moved by
/// `shift`) and, interleaved, another robot's (label "other").
void writeObservationsFormat(const std::string& path,
                             const mrpt::math::TPoint3D& shift = {0, 0, 0}) {
  mrpt::io::CFileGZOutputStream f(path);
  auto ar = mrpt::serialization::archiveFrom(f);
  for (int k = 0; k < kObservations; ++k) {
    writeRobotPose(ar, k, "target", nullptr, shift);
    writeRobotPose(ar, k, "other");
  }
}

/// Actions/sensory-frames format: per frame an odometry action (the target's motion since the
/// previous frame) and a sensory frame with the same CObservationRobotPose.
void writeFramesFormat(const std::string& path, bool gzip) {
  std::unique_ptr<mrpt::io::CStream> f;
  if (gzip)
    f = std::make_unique<mrpt::io::CFileGZOutputStream>(path);
  else
    f = std::make_unique<mrpt::io::CFileOutputStream>(path);
  auto ar = mrpt::serialization::archiveFrom(*f);
  for (int k = 0; k < kObservations; ++k) {
    mrpt::obs::CActionCollection acts;
    mrpt::obs::CActionRobotMovement2D move;
    mrpt::obs::CActionRobotMovement2D::TMotionModelOptions mm;
    const double step = k == 0 ? 0.0 : kSpeed * kObsPeriod;
    move.computeFromOdometry(mrpt::poses::CPose2D(step, 0, 0), mm);
    move.timestamp = stampOf(k);
    acts.insert(move);
    ar << acts;
    mrpt::obs::CSensoryFrame sf;
    writeRobotPose(ar, k, "target", &sf);
    ar << sf;
  }
}

/// Observations format: the observer robot's CObservationOdometry (standing at (1, -6), facing
/// +y) and its CObservationBearingRange of the target (landmark 7) and of a decoy (landmark 3).
void writeBearingRange(const std::string& path) {
  mrpt::io::CFileGZOutputStream f(path);
  auto ar = mrpt::serialization::archiveFrom(f);
  const mrpt::poses::CPose3D observer(1.0, -6.0, 0.0, M_PI / 2, 0, 0);
  const mrpt::poses::CPose3D sensor_on_robot(0.1, 0.0, 0.2, 0, 0, 0);
  for (int k = 0; k < kObservations; ++k) {
    mrpt::obs::CObservationOdometry odo;
    odo.timestamp = stampOf(k) - std::chrono::milliseconds(20);
    odo.odometry = mrpt::poses::CPose2D(0, 0, 0);  // the observer does not move
    ar << odo;
    mrpt::obs::CObservationBearingRange br;
    br.sensorLabel = "beacons";
    br.timestamp = stampOf(k);
    br.sensorLocationOnRobot = sensor_on_robot;
    mrpt::math::TPoint3D target = truth(k);
    target.z = 0.0;
    // The target in the sensor frame: robot pose at the origin of the odometry frame ...
    double lx, ly, lz;
    (observer + sensor_on_robot).inverseComposePoint(target.x, target.y, target.z, lx, ly, lz);
    mrpt::obs::CObservationBearingRange::TMeasurement decoy{};
    decoy.range = 1.0f;
    decoy.landmarkID = 3;
    mrpt::obs::CObservationBearingRange::TMeasurement m{};
    m.range = static_cast<float>(std::sqrt(lx * lx + ly * ly + lz * lz));
    m.yaw = static_cast<float>(std::atan2(ly, lx));
    m.pitch = static_cast<float>(-std::asin(lz / m.range));
    m.landmarkID = 7;
    br.sensedData = {decoy, m};
    ar << br;
  }
}

std::vector<char> readBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void writeBytes(const std::string& path, const std::vector<char>& b, std::size_t n) {
  std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(n));
}

std::size_t replanBound(double duration, double period) {
  return static_cast<std::size_t>(duration / period);
}

}  // namespace

TEST_F(PlaybackTest, ObservationsFormatReplaysEveryObservationWithPlans) {
  const std::string rawlog = (dir_ / "obs.rawlog").string();
  writeObservationsFormat(rawlog);
  const PlaybackScenario ps =
      loadPlaybackScenario(writeIni(rawlog, "source = robot_pose\nsensor_label = target"));
  ASSERT_EQ(ps.observations.size(), static_cast<std::size_t>(kObservations));
  EXPECT_EQ(ps.stats.entries, static_cast<std::size_t>(2 * kObservations));
  EXPECT_EQ(ps.stats.target_candidates, static_cast<std::size_t>(kObservations));
  for (int k = 0; k < kObservations; ++k) {
    EXPECT_EQ(ps.observations[k].stamp, stampOf(k));
    EXPECT_NEAR(ps.observations[k].position.x, truth(k).x, kTol);
    EXPECT_NEAR(ps.observations[k].position.z, 0.3, kTol);  // z_offset
  }
  const RunRecord rec = replay(ps);
  EXPECT_EQ(rec.observations.size(), static_cast<std::size_t>(kObservations));
  // Samples every dt from the first observation to the last plus the tail.
  const double span = kObsPeriod * (kObservations - 1);
  EXPECT_EQ(rec.samples.size(),
            static_cast<std::size_t>(std::floor((span + 1.0) / 0.05 + 1e-9)) + 1);
  std::size_t observed = 0;
  for (const auto& s : rec.samples) observed += s.observed;
  EXPECT_EQ(observed, static_cast<std::size_t>(
                          kObservations));  // one observation per 0.2 s, ticks every 0.05 s
  // At least one replan per replan period over the chase, at most one per navigation step.
  EXPECT_GE(rec.replans.size(), replanBound(span, ps.scenario.chase.pipeline.replan_period));
  EXPECT_LE(rec.replans.size(), rec.samples.size() + static_cast<std::size_t>(kObservations));
  std::size_t adopted = 0;
  for (const auto& r : rec.replans) adopted += r.ok;
  EXPECT_GT(adopted, rec.replans.size() / 2);
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.0);
}

TEST_F(PlaybackTest, BothFormatsGiveTheSameRunAndOdometryIntegratesToTheTruth) {
  const std::string obs = (dir_ / "obs.rawlog").string(),
                    frames = (dir_ / "frames.rawlog").string();
  writeObservationsFormat(obs);
  writeFramesFormat(frames, true);
  const PlaybackScenario a =
      loadPlaybackScenario(writeIni(obs, "source = robot_pose\nsensor_label = target"));
  const PlaybackScenario b =
      loadPlaybackScenario(writeIni(frames, "source = robot_pose\nsensor_label = target"));
  EXPECT_EQ(b.stats.entries, static_cast<std::size_t>(kObservations));  // action + frame pairs
  ASSERT_EQ(a.observations.size(), b.observations.size());
  const RunRecord ra = replay(a), rb = replay(b);
  ASSERT_EQ(ra.replans.size(), rb.replans.size());
  for (std::size_t i = 0; i < ra.replans.size(); ++i) {
    EXPECT_EQ(ra.replans[i].t, rb.replans[i].t);
    ASSERT_EQ(ra.replans[i].planned.size(), rb.replans[i].planned.size());
    for (std::size_t j = 0; j < ra.replans[i].planned.size(); ++j)
      EXPECT_NEAR(ra.replans[i].planned[j].x, rb.replans[i].planned[j].x, kTol);
  }
  // The same frames with the robot itself as the target: odometry increments from the first
  // pose (the odometry frame's origin), so the path is the truth shifted by truth(0).
  const PlaybackScenario c = loadPlaybackScenario(writeIni(frames, "source = robot"));
  ASSERT_EQ(c.observations.size(), static_cast<std::size_t>(kObservations));
  EXPECT_EQ(c.stats.odometry_source, "actions");
  for (int k = 0; k < kObservations; ++k) {
    EXPECT_NEAR(c.observations[k].position.x, truth(k).x - truth(0).x, kPoseTol) << k;
    EXPECT_NEAR(c.observations[k].position.y, 0.0, kPoseTol) << k;
  }
}

TEST_F(PlaybackTest, BearingRangeCombinedWithTheObserverPoseGivesTheTarget) {
  const std::string rawlog = (dir_ / "br.rawlog").string();
  writeBearingRange(rawlog);
  // The observer's odometry starts at the identity: give its real pose through a path file.
  const std::string path_file = (dir_ / "observer.txt").string();
  {
    std::ofstream f(path_file);
    f.precision(17);
    for (int k = -1; k <= kObservations; ++k)
      f << kEpoch + kObsPeriod * k << " 1 -6 0 " << M_PI / 2 << " 0 0\n";
  }
  const PlaybackScenario ps = loadPlaybackScenario(
      writeIni(rawlog, "source = bearing_range\nsensor_label = beacons\nlandmark_id = 7",
               "[playback.robot]\npath = file\nfile = observer.txt\n"));
  ASSERT_EQ(ps.observations.size(), static_cast<std::size_t>(kObservations));
  for (int k = 0; k < kObservations; ++k) {
    EXPECT_NEAR(ps.observations[k].position.x, truth(k).x, kPoseTol) << k;
    EXPECT_NEAR(ps.observations[k].position.y, truth(k).y, kPoseTol) << k;
    EXPECT_NEAR(ps.observations[k].position.z, 0.3, kPoseTol) << k;
  }
}

TEST_F(PlaybackTest, RunFolderHoldsTheOutputsAndTheRawlogReplaysAgain) {
  const std::string rawlog = (dir_ / "obs.rawlog").string();
  writeObservationsFormat(rawlog);
  const PlaybackScenario ps =
      loadPlaybackScenario(writeIni(rawlog, "source = robot_pose\nsensor_label = target"));
  const PlaybackOutput out = runPlayback(ps, (dir_ / "out").string());
  for (const char* f : {kMetricsJsonFile, kRunRawlogFile, kTopDownPngFile, kTimePlotsPngFile,
                        "config.ini", kPlaybackInfoFile})
    EXPECT_TRUE(fs::exists(fs::path(out.directory) / f)) << f;
  for (const auto& e : fs::directory_iterator(dir_ / "out"))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  // The output rawlog replays: its target observations are the ones used.
  const PlaybackScenario again =
      loadPlaybackScenario(writeIni((fs::path(out.directory) / kRunRawlogFile).string(),
                                    "source = robot_pose\nsensor_label = target_observation"));
  ASSERT_EQ(again.observations.size(), ps.observations.size());
  for (std::size_t k = 0; k < ps.observations.size(); ++k) {
    EXPECT_EQ(again.observations[k].stamp, ps.observations[k].stamp);
    EXPECT_NEAR(again.observations[k].position.x, ps.observations[k].position.x, kTol);
  }
}

// [mapping] mode = online in playback: the drone's sensor casts on the playback's map, the
// planner plans on the map built from it, and the run reports the map metrics as a simulated
// one does.
TEST_F(PlaybackTest, OnlineMappingBuildsTheMapFromThePlaybackMapAndReportsItsMetrics) {
  const std::string rawlog = (dir_ / "obs.rawlog").string();
  writeObservationsFormat(rawlog);
  const std::string ini = writeIni(rawlog, "source = robot_pose\nsensor_label = target");
  const PlaybackScenario known = loadPlaybackScenario(ini);
  EXPECT_EQ(known.scenario.mapping.mode, MappingOptions::Mode::kKnown);
  EXPECT_TRUE(replay(known).scans.empty());
  const PlaybackScenario ps = loadPlaybackScenario(ini, {"mapping.mode=online"});
  ASSERT_EQ(ps.scenario.mapping.mode, MappingOptions::Mode::kOnline);
  const PlaybackOutput out = runPlayback(ps, (dir_ / "out").string());
  const RunRecord& rec = out.record;
  const RunMetrics& m = out.metrics;
  // Scans at [mapping] rate over the replay, each cycle timed.
  EXPECT_NEAR(static_cast<double>(m.map_scans), ps.scenario.mapping.rate * m.sim_duration_s, 2.0);
  EXPECT_GT(m.timing_map_update_ms.median, 0.0);
  EXPECT_GT(m.timing_map_cycle_cpu_ms.median, 0.0);
  EXPECT_GE(m.timing_map_cycle_cpu_ms.p99, m.timing_map_cycle_cpu_ms.median);
  EXPECT_GT(m.envelope_seen_fraction, 0.0);
  EXPECT_LT(m.envelope_seen_fraction, 1.0);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.0);
  // The rays were cast on the playback's map: every cell seen occupied is occupied there, and
  // the pillar was seen.
  ASSERT_TRUE(rec.online_map);
  const OccupancyGrid& truth_grid = ps.scenario.collision_grid;
  const GridGeometry& g = rec.online_map->geometry();
  ASSERT_EQ(g.size(), truth_grid.geometry().size());
  std::size_t seen_occupied = 0, pillar_seen = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t n = g.index(i, j, k);
        if (rec.online_map->cellAtIndex(n) != OccupancyGrid::kOccupied) continue;
        ++seen_occupied;
        EXPECT_EQ(truth_grid.cellAtIndex(n), OccupancyGrid::kOccupied) << i << " " << j << " " << k;
        const auto p = g.cellCenter(i, j, k);
        pillar_seen += std::abs(p.x) < 0.7 && std::abs(p.y - 0.4) < 0.7;
      }
  EXPECT_GT(seen_occupied, 0u);
  EXPECT_GT(pillar_seen, 0u);
  // The outputs: the map metrics in metrics.json and the known-space figure.
  std::stringstream js;
  js << std::ifstream(fs::path(out.directory) / kMetricsJsonFile).rdbuf();
  for (const char* k : {"\"map_scans\": ", "\"map_cycle_cpu\": {\"median\": ", "\"p99\": "})
    EXPECT_NE(js.str().find(k), std::string::npos) << k;
  EXPECT_EQ(js.str().find("\"map_scans\": 0,"), std::string::npos);
  EXPECT_TRUE(fs::exists(fs::path(out.directory) / "known_space.png"));
}

// The playback app gets the footage and the 3D scene of [output], as a simulated run does.
TEST_F(PlaybackTest, OutputSectionAddsTheVideoAndTheScene) {
  const std::string rawlog = (dir_ / "obs.rawlog").string();
  writeObservationsFormat(rawlog);
  const PlaybackScenario ps = loadPlaybackScenario(
      writeIni(rawlog, "source = robot_pose\nsensor_label = target",
               "[output]\nvideo = onboard\nvideo_width = 64\nvideo_height = 48\nscene3d = true\n"));
  int render_calls = 0;
  const PlaybackOutput out =
      runPlayback(ps, (dir_ / "out").string(), {}, [&](double, double) { ++render_calls; });
  for (const char* f : {kOnboardVideoFile, kContactSheetFile, kRunSceneFile})
    EXPECT_TRUE(fs::exists(fs::path(out.directory) / f)) << f;
  const auto& S = out.record.samples;
  ASSERT_FALSE(S.empty());
  EXPECT_EQ(render_calls, std::lround((S.back().t - S.front().t) * 10) + 1);
}

TEST_F(PlaybackTest, TruncatedRawlogFailsNamingTheEntry) {
  for (const bool gzip : {true, false}) {
    const std::string full = (dir_ / "full.rawlog").string(), cut = (dir_ / "cut.rawlog").string();
    writeFramesFormat(full, gzip);
    const auto bytes = readBytes(full);
    writeBytes(cut, bytes,
               bytes.size() / 2 + 7);  // frames have equal sizes: off an object boundary
    try {
      loadPlaybackScenario(writeIni(cut, "source = robot_pose\nsensor_label = target"));
      ADD_FAILURE() << "a truncated rawlog was accepted (gzip " << gzip << ")";
    } catch (const InputFileError& e) {
      EXPECT_EQ(e.where(), InputFileError::Where::kEntry) << e.what();
      EXPECT_GT(e.index(), 0u);
      EXPECT_LT(e.index(), static_cast<std::size_t>(2 * kObservations));
      EXPECT_NE(std::string(e.what()).find("entry " + std::to_string(e.index())), std::string::npos)
          << e.what();
    }
  }
}

TEST_F(PlaybackTest, NoTargetObservationsIsAClearError) {
  const std::string rawlog = (dir_ / "obs.rawlog").string();
  writeObservationsFormat(rawlog);
  EXPECT_TRUE(test::throwsMentioning<InputFileError>(
      [&] { loadPlaybackScenario(writeIni(rawlog, "source = robot_pose\nsensor_label = drone")); },
      {"no target observations", "other x" + std::to_string(kObservations)}));  // the labels found
}

TEST_F(PlaybackTest, ObservationsInAnotherFrameThanTheMapAreAnError) {
  // The target's poses in an odometry frame 10 m away from the map's: every one outside it.
  const std::string rawlog = (dir_ / "shifted.rawlog").string();
  writeObservationsFormat(rawlog, {10, 0, 0});
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(
      [&] { loadPlaybackScenario(writeIni(rawlog, "source = robot_pose\nsensor_label = target")); },
      {"the target's frame disagrees with the map", "outside the map's bounds", "(100 %)",
       "[playback.robot] path", "pf-localization"}));
}

TEST_F(PlaybackTest, ObservationsThroughAnObstacleAreAWarningInTheVerdict) {
  // Moved onto y = 0.4, the target walks through the pillar (|x| <= 0.6) for 1.2 m of 5.4 m.
  const std::string rawlog = (dir_ / "through.rawlog").string();
  writeObservationsFormat(rawlog, {0, 2.4, 0});
  const PlaybackScenario ps =
      loadPlaybackScenario(writeIni(rawlog, "source = robot_pose\nsensor_label = target"));
  ASSERT_EQ(ps.scenario.warnings.size(), 1u);
  const std::string& w = ps.scenario.warnings[0];
  EXPECT_NE(w.find("inside obstacles for 2"), std::string::npos) << w;  // 20-24 %
  EXPECT_NE(w.find("[playback.target] source, z_offset"), std::string::npos) << w;
  const RunRecord rec = replay(ps);
  ASSERT_EQ(rec.warnings, ps.scenario.warnings);
  const RunVerdict v = computeVerdict(rec, computeMetrics(rec));
  EXPECT_NE(v.level, VerdictLevel::kOk);
  EXPECT_NE(v.summary().find("warning before the run: the target's path lies inside obstacles"),
            std::string::npos)
      << v.summary();
}

TEST_F(PlaybackTest, UnknownSectionsAndKeysAreErrors) {
  const std::string rawlog = (dir_ / "obs.rawlog").string();
  writeObservationsFormat(rawlog);
  EXPECT_THROW(loadPlaybackScenario(writeIni(rawlog, "source = robot_pose", "[playbak]\nx = 1\n")),
               ConfigError);
  EXPECT_THROW(loadPlaybackScenario(writeIni(rawlog, "source = robot_pose\nsensor_lable = target")),
               ConfigError);
  EXPECT_THROW(loadPlaybackScenario(writeIni(rawlog, "source = camera")), ConfigError);
  EXPECT_THROW(
      loadPlaybackScenario(writeIni(rawlog, "source = robot_pose"), {"playback.target.speed=-1"}),
      ConfigError);
}

TEST_F(PlaybackTest, RunNamesThatLeaveTheOutputFolderAreRefused) {
  const std::string rawlog = (dir_ / "obs.rawlog").string();
  writeObservationsFormat(rawlog);
  for (const std::string name : {"..", ".", "../victim", "/tmp/victim", "a/b"}) {
    EXPECT_TRUE(test::throwsMentioning<ConfigError>(
        [&] {
          loadPlaybackScenario(writeIni(rawlog, "source = robot_pose"), {"playback.name=" + name});
        },
        {"[playback] name = " + name + ":"}));
  }
}

TEST_F(PlaybackTest, ThreeDScansBuildAnOctoMapWithTheWallAndFreeSpace) {
  // One point cloud of a wall at x = 3.5 (y in [-3, 3], z in [0, 2.4]) seen from (0, 0, 1), then
  // the target observations; no odometry, so the cloud is inserted at the identity.
  const std::string rawlog = (dir_ / "cloud.rawlog").string();
  {
    mrpt::io::CFileGZOutputStream f(rawlog);
    auto ar = mrpt::serialization::archiveFrom(f);
    mrpt::obs::CObservationPointCloud pc;
    pc.sensorLabel = "lidar";
    pc.timestamp = stampOf(0);
    pc.sensorPose = mrpt::poses::CPose3D(0, 0, 1, 0, 0, 0);
    auto pts = mrpt::maps::CSimplePointsMap::Create();
    for (double y = -3; y <= 3 + kTol; y += 0.05)
      for (double z = 0; z <= 2.4 + kTol; z += 0.05)
        pts->insertPoint(3.5f, static_cast<float>(y), static_cast<float>(z - 1.0));
    pc.pointcloud = pts;
    ar << pc;
    // The same wall seen from 3 m further back, so that the rays cover the target's path.
    auto back = mrpt::maps::CSimplePointsMap::Create();
    for (std::size_t i = 0; i < pts->size(); ++i) {
      float x, y, z;
      pts->getPoint(i, x, y, z);
      back->insertPoint(x + 3.0f, y, z);
    }
    pc.sensorPose = mrpt::poses::CPose3D(-3, 0, 1, 0, 0, 0);
    pc.pointcloud = back;
    ar << pc;
    // The target walks along y = 0 at z = 0.95, where the rays crossed.
    for (int k = 0; k < kObservations; ++k) writeRobotPose(ar, k, "target", nullptr, {0, 2, 0});
  }
  const std::string ini = writeIni(rawlog, "source = robot_pose\nsensor_label = target",
                                   "[playback.octomap]\nresolution = 0.1\nmax_range = 8\n");
  const PlaybackScenario ps =
      loadPlaybackScenario(ini, {"playback.map.source=scans_3d", "playback.target.z_offset=0.95"});
  EXPECT_EQ(ps.stats.scans_3d_inserted, 2u);
  const OccupancyGrid& g = ps.scenario.collision_grid;
  EXPECT_EQ(g.cellAt({3.5, 0.0, 1.0}), OccupancyGrid::kOccupied);  // the wall
  EXPECT_EQ(g.cellAt({1.5, 0.0, 1.0}), OccupancyGrid::kFree);      // a ray crossed it
  EXPECT_EQ(g.cellAt({5.0, 0.0, 1.0}, OccupancyGrid::kUnknown),
            OccupancyGrid::kUnknown);  // behind the wall
}

TEST(PlaybackFloorPath, GoesThroughTheDoorKeepingClearance) {
  // 10 m x 6 m at 0.1 m, one layer; a wall at x in [4.9, 5.1] with a 1.2 m door at y in [2.4, 3.6].
  GridGeometry g;
  g.min = {0, 0, 0};
  g.resolution = 0.1;
  g.nx = 100;
  g.ny = 60;
  g.nz = 1;
  OccupancyGrid grid(g);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 49; i <= 50; ++i)
      if (j < 24 || j >= 36) grid.setCell(i, j, 0, OccupancyGrid::kOccupied);
  constexpr double kClearance = 0.3;
  const FloorPathResult r =
      planFloorPath(grid, {{1.05, 0.55, 0.05}, {9.05, 0.55, 0.05}}, kClearance);
  ASSERT_EQ(r.status, FloorPathResult::Status::kOk) << r.message;
  // Brute force: every point of the path keeps the clearance from every occupied cell centre.
  double min_d = 1e9;
  for (std::size_t s = 0; s + 1 < r.path.size(); ++s)
    for (int u = 0; u <= 100; ++u) {
      const double x = r.path[s].x + u / 100.0 * (r.path[s + 1].x - r.path[s].x);
      const double y = r.path[s].y + u / 100.0 * (r.path[s + 1].y - r.path[s].y);
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
          if (grid.occupied(i, j, 0)) {
            const auto c = g.cellCenter(i, j, 0);
            min_d = std::min(min_d, std::hypot(c.x - x, c.y - y));
          }
    }
  EXPECT_GE(min_d, kClearance - kTol);
  EXPECT_NEAR(r.min_clearance, min_d, 0.5 * g.resolution);
  // It is at least the detour through the door's passable gap, and not much more.
  const double gap_low = 2.4 + kClearance;  // lowest passable y in the door (cell centres)
  const double lower =
      std::hypot(5.0 - 1.05, gap_low - 0.55) + std::hypot(9.05 - 5.0, gap_low - 0.55);
  EXPECT_GE(r.length, lower - g.resolution);
  EXPECT_LE(r.length, 1.1 * lower);
  EXPECT_NEAR(r.path.front().z, 0.05, kTol);
}

TEST(PlaybackFloorPath, BlockedWaypointAndNoPathAreStatuses) {
  GridGeometry g;
  g.resolution = 0.1;
  g.nx = 40;
  g.ny = 20;
  g.nz = 1;
  OccupancyGrid grid(g);
  for (int j = 0; j < g.ny; ++j) grid.setCell(20, j, 0, OccupancyGrid::kOccupied);  // a closed wall
  EXPECT_EQ(planFloorPath(grid, {{0.5, 1.0, 0.05}, {3.5, 1.0, 0.05}}, 0.2).status,
            FloorPathResult::Status::kNoPath);
  EXPECT_EQ(planFloorPath(grid, {{2.05, 1.0, 0.05}, {3.5, 1.0, 0.05}}, 0.2).status,
            FloorPathResult::Status::kBlockedWaypoint);
  EXPECT_EQ(planFloorPath(grid, {{0.5, 1.0, 7.0}, {3.5, 1.0, 7.0}}, 0.2).status,
            FloorPathResult::Status::kBlockedWaypoint);
  EXPECT_THROW(planFloorPath(grid, {{0.5, 1.0, 0.05}}, 0.2), std::invalid_argument);
  EXPECT_THROW(planFloorPath(OccupancyGrid(), {{0, 0, 0}, {1, 1, 0}}, 0.2), std::invalid_argument);
}

TEST(PlaybackShippedSequence, SenaFacultyReplaysWithoutCollision) {
  const std::string ini = std::string(CINECHASER_SHARE_DIR) + "/playback/sena_faculty.ini";
  if (!std::filesystem::exists(mrpt::system::find_mrpt_shared_dir() +
                               "/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog"))
    GTEST_SKIP() << "mrpt-common is not installed: no SENA rawlog (apt-get install mrpt-common)";
  constexpr double kDuration = 25.0;  // [s] of the 58.8 s loop, to keep the test fast
  const PlaybackScenario ps =
      loadPlaybackScenario(ini, {"playback.duration=" + std::to_string(kDuration)});
  ASSERT_TRUE(ps.stats.laser.has_value());
  EXPECT_EQ(ps.stats.laser->scans,
            ps.stats.classes.at("mrpt::obs::CObservation2DRangeScan"));  // every scan built the map
  EXPECT_GT(ps.observations.size(), 80u);                                // ~3.8 Hz over kDuration
  EXPECT_LE(secondsBetween(ps.observations.front().stamp, ps.observations.back().stamp), kDuration);
  const RunRecord rec = replay(ps);
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.0);
  EXPECT_GE(static_cast<std::size_t>(m.replans),
            replanBound(kDuration, ps.scenario.chase.pipeline.replan_period));
  EXPECT_GT(m.flight_distance_m, 0.5 * ps.scenario.target.length());  // it followed the robot
}

// The map built from SENA's 2D scans starts at the scans' bounds, not on a multiple of its
// resolution: the online map takes the aligned grid covering it, and the drone's sensor still
// casts on the laser map itself.
TEST(PlaybackShippedSequence, SenaFacultyReplaysOnTheOnlineMap) {
  const std::string ini = std::string(CINECHASER_SHARE_DIR) + "/playback/sena_faculty.ini";
  if (!std::filesystem::exists(mrpt::system::find_mrpt_shared_dir() +
                               "/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog"))
    GTEST_SKIP() << "mrpt-common is not installed: no SENA rawlog (apt-get install mrpt-common)";
  constexpr double kDuration = 10.0;  // [s] of the loop
  const PlaybackScenario ps =
      loadPlaybackScenario(ini, {"playback.duration=" + std::to_string(kDuration),
                                 "laser_map.resolution=0.2", "mapping.mode=online"});
  const GridGeometry& truth = ps.scenario.collision_grid.geometry();
  const double q = truth.min.x / truth.resolution;
  ASSERT_GT(std::abs(q - std::round(q)), 1e-3) << "the laser map happens to be aligned";
  const RunRecord rec = replay(ps);
  const RunMetrics m = computeMetrics(rec);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_m, 0.0);
  EXPECT_GT(m.map_scans, 0);
  ASSERT_TRUE(rec.online_map);
  const GridGeometry& g = rec.online_map->geometry();
  EXPECT_EQ(g.resolution, truth.resolution);
  // Every cell seen occupied overlaps a wall cell of the laser map (within half a cell).
  std::size_t occupied = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        if (rec.online_map->cell(i, j, k) != OccupancyGrid::kOccupied) continue;
        ++occupied;
        const auto c = g.cellCenter(i, j, k);
        bool wall = false;
        for (double dx : {-0.5, 0.5})
          for (double dy : {-0.5, 0.5})
            for (double dz : {-0.5, 0.5}) {
              const auto t = truth.cellOf(
                  {c.x + dx * g.resolution, c.y + dy * g.resolution, c.z + dz * g.resolution});
              wall = wall || (truth.validCell(t[0], t[1], t[2]) &&
                              ps.scenario.collision_grid.cell(t[0], t[1], t[2]) ==
                                  OccupancyGrid::kOccupied);
            }
        EXPECT_TRUE(wall) << i << " " << j << " " << k;
      }
  EXPECT_GT(occupied, 0u);
}

namespace {

/// The observations format with the target's observation k replaced by `bad[k]` where given.
void writeWithBadObservations(const std::string& path,
                              const std::map<int, mrpt::math::TPoint3D>& bad) {
  mrpt::io::CFileGZOutputStream f(path);
  auto ar = mrpt::serialization::archiveFrom(f);
  for (int k = 0; k < kObservations; ++k) {
    auto o = mrpt::obs::CObservationRobotPose::Create();
    o->sensorLabel = "target";
    o->timestamp = stampOf(k);
    const auto it = bad.find(k);
    const auto p = it == bad.end() ? truth(k) : it->second;
    o->pose.mean = mrpt::poses::CPose3D(p.x, p.y, p.z, 0, 0, 0);
    ar << *o;
  }
}

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

}  // namespace

// NaN, infinite and absurdly far observations (1e9 m, 1e200 m: every line-of-sight query
// would be meaningless or unbounded) are dropped, counted and reported; the rest replays.
TEST_F(PlaybackTest, NonFiniteAndFarObservationsAreDroppedWithAWarning) {
  const std::string rawlog = (dir_ / "bad_obs.rawlog").string();
  writeWithBadObservations(rawlog, {{10, {kNan, -2, 0}},
                                    {20, {0, kInf, 0}},
                                    {30, {1e9, -2, 0}},
                                    {31, {1e200, 1e200, 0}},
                                    {32, {0, -2, -150}}});
  const PlaybackScenario ps =
      loadPlaybackScenario(writeIni(rawlog, "source = robot_pose\nsensor_label = target"));
  ASSERT_EQ(ps.observations.size(), static_cast<std::size_t>(kObservations - 5));
  EXPECT_EQ(ps.stats.dropped_not_finite, 2u);
  EXPECT_EQ(ps.stats.dropped_far_from_map, 3u);
  EXPECT_EQ(droppedObservationsText(ps.stats),
            "2 target observation(s) with a non-finite position or stamp, 3 more than 100 m "
            "outside the map's bounds");
  for (const auto& o : ps.observations)
    EXPECT_TRUE(nearMap(o.position, ps.scenario.collision_grid.geometry()));
  const RunRecord rec = replay(ps);
  EXPECT_EQ(rec.observations.size(), static_cast<std::size_t>(kObservations - 5));
}

TEST_F(PlaybackTest, OnlyFarObservationsIsAClearErrorAndFarViaPointsAreRefused) {
  std::map<int, mrpt::math::TPoint3D> all_far;
  for (int k = 0; k < kObservations; ++k) all_far[k] = {5e3 + k, -2, 0};
  const std::string far = (dir_ / "far.rawlog").string();
  writeWithBadObservations(far, all_far);
  EXPECT_TRUE(test::throwsMentioning<InputFileError>(
      [&] { loadPlaybackScenario(writeIni(far, "source = robot_pose\nsensor_label = target")); },
      {"no target observations",
       "dropped 46 target observation(s) more than 100 m outside the map's bounds"}));
  const std::string ok = (dir_ / "ok.rawlog").string();
  writeObservationsFormat(ok);
  EXPECT_TRUE(test::throwsMentioning<ConfigError>(
      [&] {
        loadPlaybackScenario(writeIni(ok, "source = robot_pose\nsensor_label = target"),
                             {"playback.via_points=1e6 0 0.3"});
      },
      {"[playback] via_points = ", "more than 100 m outside the map's grid"}));
}
