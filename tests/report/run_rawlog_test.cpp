#include <cinechaser/core/Time.h>
#include <cinechaser/io/RawlogReader.h>
#include <cinechaser/report/RunRawlog.h>
#include <gtest/gtest.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservationPointCloud.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/system/filesystem.h>

#include <cstdlib>
#include <regex>

#include "IoTestUtil.h"
#include "SyntheticRun.h"

namespace cinechaser {
namespace {

constexpr double kStampTol = 1e-6;  // [s] Clock resolution is 100 ns
constexpr double kFloatTol = 1e-5;  // [m] point clouds store floats

TEST(RunRawlog, ReadsBackWithTheExpectedEntriesPerLabel) {
  const RunRecord run = testing::syntheticRun(50);
  testing::TempDir d;
  const auto path = d.file("run.rawlog");
  const auto written = writeRunRawlog(path, run);
  const std::map<std::string, std::size_t> expected = {{kRawlogTargetObservation, 25},
                                                       {kRawlogTargetTruth, 50},
                                                       {kRawlogDrone, 50},
                                                       {kRawlogPlan, 10},
                                                       {kRawlogViewpoints, 10},
                                                       {kRawlogPrediction, 10}};
  EXPECT_EQ(written, expected);
  EXPECT_EQ(d.list(), std::vector<std::string>{"run.rawlog"});

  std::map<std::string, std::size_t> read;
  std::size_t drones = 0, plans = 0;
  Timestamp last{};
  RawlogReader reader(path);
  RawlogReader::Entry e;
  while (reader.next(e)) {
    ASSERT_TRUE(e.observation) << "observations format expected";
    const auto& o = *e.observation;
    ++read[o.sensorLabel];
    EXPECT_GE(o.timestamp, last) << "entries sorted by time";
    last = o.timestamp;
    if (o.sensorLabel == kRawlogDrone) {
      const auto* p = dynamic_cast<const mrpt::obs::CObservationRobotPose*>(&o);
      ASSERT_NE(p, nullptr);
      const RunSample& s = run.samples[drones++];
      EXPECT_NEAR(secondsBetween(run.start, o.timestamp), s.t, kStampTol);
      EXPECT_NEAR(p->pose.mean.x(), s.chaser.x, kFloatTol);
      EXPECT_NEAR(p->pose.mean.z(), s.chaser.z, kFloatTol);
      EXPECT_NEAR(p->pose.mean.yaw(), s.yaw, kFloatTol);
    }
    if (o.sensorLabel == kRawlogPlan) {
      const auto* c = dynamic_cast<const mrpt::obs::CObservationPointCloud*>(&o);
      ASSERT_NE(c, nullptr);
      ASSERT_TRUE(c->pointcloud);
      const ReplanRecord& r = run.replans[plans++];
      ASSERT_EQ(c->pointcloud->size(), r.planned.size());
      float x = 0, y = 0, z = 0;
      c->pointcloud->getPoint(5, x, y, z);
      EXPECT_NEAR(x, r.planned[5].x, kFloatTol);
      EXPECT_NEAR(z, r.planned[5].z, kFloatTol);
    }
  }
  EXPECT_EQ(read, expected);
}

TEST(RunRawlog, DepthScansAreSensorFramePointCloudsWithTheSensorPose) {
  RunRecord run = testing::syntheticRun(10);
  for (int n = 0; n < 3; ++n) {
    ScanRecord sc;
    sc.t = 0.1 * n;
    sc.origin = {1.0 + n, -2.0, 1.5};
    sc.yaw = 0.3 * n;
    sc.pitch_down = 0.2;
    sc.points = {{2.0, 0.5, -0.25}, {3.0, -1.0, 0.5 * n}};
    run.scans.push_back(sc);
  }
  testing::TempDir d;
  const auto written = writeRunRawlog(d.file("r.rawlog"), run);
  EXPECT_EQ(written.at(kRawlogDepth), 3u);
  RawlogReader reader(d.file("r.rawlog"));
  RawlogReader::Entry e;
  std::size_t n = 0;
  while (reader.next(e)) {
    if (e.observation->sensorLabel != kRawlogDepth) continue;
    const auto* c = dynamic_cast<const mrpt::obs::CObservationPointCloud*>(e.observation.get());
    ASSERT_NE(c, nullptr);
    const ScanRecord& sc = run.scans[n++];
    EXPECT_NEAR(secondsBetween(run.start, c->timestamp), sc.t, kStampTol);
    EXPECT_NEAR(c->sensorPose.x(), sc.origin.x, kFloatTol);
    EXPECT_NEAR(c->sensorPose.yaw(), sc.yaw, kFloatTol);
    EXPECT_NEAR(c->sensorPose.pitch(), sc.pitch_down, kFloatTol);
    ASSERT_EQ(c->pointcloud->size(), 2u);
    float x = 0, y = 0, z = 0;
    c->pointcloud->getPoint(1, x, y, z);
    EXPECT_NEAR(z, sc.points[1].z, kFloatTol);
    // The world-frame return: the sensor pose composed with the sensor-frame point.
    const auto w = c->sensorPose.composePoint(mrpt::math::TPoint3D(x, y, z));
    const auto expect =
        mrpt::poses::CPose3D(sc.origin.x, sc.origin.y, sc.origin.z, sc.yaw, sc.pitch_down, 0)
            .composePoint(sc.points[1]);
    EXPECT_NEAR(w.distanceTo(expect), 0.0, kFloatTol * 10);
  }
  EXPECT_EQ(n, 3u);
}

TEST(RunRawlog, EmptyPlanStillGivesOnePlanEntryPerReplan) {
  RunRecord run = testing::syntheticRun(10);
  for (auto& r : run.replans) {
    r.planned.clear();
    r.viewpoints.clear();
    r.predicted_target.clear();
  }
  testing::TempDir d;
  const auto written = writeRunRawlog(d.file("r.rawlog"), run);
  EXPECT_EQ(written.at(kRawlogPlan), run.replans.size());
  EXPECT_EQ(written.count(kRawlogViewpoints), 0u);
  RawlogReader reader(d.file("r.rawlog"));
  RawlogReader::Entry e;
  std::size_t n = 0;
  while (reader.next(e)) ++n;
  EXPECT_EQ(n, 10u + 10u + 5u + run.replans.size());
}

TEST(RunRawlog, UnwritableFolderThrows) {
  EXPECT_THROW(writeRunRawlog("/nonexistent_dir_cinechaser/run.rawlog", testing::syntheticRun(5)),
               std::runtime_error);
}

/// `rawlog-edit --info` from the file's folder (it mishandles absolute paths; REFERENCE.md).
TEST(RunRawlog, RawlogEditInfoOpensIt) {
  if (std::system("command -v rawlog-edit > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "rawlog-edit not installed (Debian package mrpt-apps)";
  testing::TempDir d;
  writeRunRawlog(d.file("run.rawlog"), testing::syntheticRun(20));
  const std::string cmd =
      "cd '" + d.path().string() + "' && rawlog-edit --info -i run.rawlog > info.txt 2>&1";
  const int rc = std::system(cmd.c_str());
  const std::string out = testing::readText(d.file("info.txt"));
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("Observations format               : Yes"), std::string::npos) << out;
  EXPECT_NE(out.find("Overall number of objects         : 62"), std::string::npos)
      << out;  // 20+20+10+3*4
  for (const auto& [label, n] :
       std::vector<std::pair<std::string, int>>{{kRawlogDrone, 20},
                                                {kRawlogTargetTruth, 20},
                                                {kRawlogTargetObservation, 10},
                                                {kRawlogPlan, 4}}) {
    const std::regex line(" " + label + " /\\s+" + std::to_string(n) + " /");
    EXPECT_TRUE(std::regex_search(out, line)) << label << "\n" << out;
  }
}

}  // namespace
}  // namespace cinechaser
