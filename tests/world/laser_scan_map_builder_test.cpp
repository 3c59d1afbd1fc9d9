// LaserScanMapBuilder::fromRawlog: every entry of an intact rawlog is read; a truncated one
// (a small synthetic rawlog cut inside each of several objects, and the SENA dataset cut at
// several fractions) is rejected with InputFileError naming the file and the entry where it
// broke, and nothing is printed.
#include <cinechaser/io/InputFileError.h>
#include <cinechaser/world/LaserScanMapBuilder.h>
#include <gtest/gtest.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/serialization/CArchive.h>

#include <cmath>
#include <filesystem>

#include "ScratchFiles.h"

namespace cinechaser {
namespace {

namespace fs = std::filesystem;

constexpr int kScans = 12;     // [-] scans in the synthetic rawlog (one odometry before each)
constexpr double kRoom = 4.0;  // [m] half side of the square room the scans see
const char* kSenaRawlog =
    "/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog";

fs::path tempDir() { return test::scratchDir("cinechaser_laser_map_test"); }

std::string readBytes(const std::string& path) { return test::readBytes(path); }

std::string writeFile(const std::string& name, const std::string& bytes) {
  return test::writeBytes(tempDir(), name, bytes);
}

/// A robot driving along +x in a square room: odometry, scan, odometry, scan... (observations
/// format, uncompressed). `ends` receives the byte offset after each object.
std::string writeSyntheticRawlog(const std::string& name, std::vector<std::size_t>& ends) {
  const std::string path = (tempDir() / name).string();
  mrpt::io::CFileOutputStream file(path);
  auto out = mrpt::serialization::archiveFrom(file);
  ends.clear();
  for (int s = 0; s < kScans; ++s) {
    const double x = -1.0 + 0.2 * s;
    mrpt::obs::CObservationOdometry odo;
    odo.timestamp = mrpt::Clock::fromDouble(100.0 + s);
    odo.odometry = mrpt::poses::CPose2D(x, 0, 0);
    out << odo;
    ends.push_back(static_cast<std::size_t>(file.getPosition()));
    mrpt::obs::CObservation2DRangeScan scan;
    scan.timestamp = mrpt::Clock::fromDouble(100.0 + s);
    scan.aperture = 2 * M_PI;
    scan.rightToLeft = true;
    scan.maxRange = 30;
    constexpr int kBeams = 360;
    scan.resizeScan(kBeams);
    for (int b = 0; b < kBeams; ++b) {
      const double a = -M_PI + 2 * M_PI * b / (kBeams - 1);
      const double c = std::cos(a), d = std::sin(a);
      // Distance from (x, 0) to the walls |X| = kRoom, |Y| = kRoom along (c, d).
      const double tx = std::abs(c) > 1e-9 ? ((c > 0 ? kRoom : -kRoom) - x) / c : 1e9;
      const double ty = std::abs(d) > 1e-9 ? (d > 0 ? kRoom : -kRoom) / d : 1e9;
      scan.setScanRange(b, static_cast<float>(std::min(tx, ty)));
      scan.setScanRangeValidity(b, true);
    }
    out << scan;
    ends.push_back(static_cast<std::size_t>(file.getPosition()));
  }
  return path;
}

LaserScanMapOptions fastOptions() {
  LaserScanMapOptions o;
  o.use_icp = false;
  o.wall_top = 0.4;
  return o;
}

/// fromRawlog(path) throws InputFileError at `entry` (any entry when entry < 0) and prints nothing.
void expectRejectedAtEntry(const std::string& path, long entry,
                           const LaserScanMapOptions& options) {
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  bool thrown = false;
  try {
    LaserScanMapBuilder::fromRawlog(path, options);
  } catch (const InputFileError& e) {
    thrown = true;
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.where(), InputFileError::Where::kEntry) << e.what();
    if (entry >= 0) {
      EXPECT_EQ(e.index(), static_cast<std::size_t>(entry)) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("entry " + std::to_string(e.index())), std::string::npos)
        << e.what();
  }
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_TRUE(thrown) << path << " was accepted";
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
}

TEST(LaserScanMapBuilderRawlog, IntactRawlogIsReadWhole) {
  std::vector<std::size_t> ends;
  const std::string path = writeSyntheticRawlog("intact.rawlog", ends);
  testing::internal::CaptureStderr();
  const auto builder = LaserScanMapBuilder::fromRawlog(path, fastOptions());
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(builder.stats().rawlog_entries, 2u * kScans);
  EXPECT_EQ(builder.stats().scans, static_cast<std::size_t>(kScans));
  EXPECT_EQ(builder.stats().odometry_steps, static_cast<std::size_t>(kScans - 1));
  EXPECT_GT(builder.grid().countOccupied(), 0u);
}

TEST(LaserScanMapBuilderRawlog, TruncatedSyntheticRawlogNamesTheEntry) {
  std::vector<std::size_t> ends;
  const std::string path = writeSyntheticRawlog("whole.rawlog", ends);
  const std::string bytes = readBytes(path);
  ASSERT_EQ(bytes.size(), ends.back());
  for (const double fraction : {0.05, 0.2, 0.4, 0.6, 0.8, 0.99}) {
    // The object holding the cut, and a cut strictly inside it (a cut on an object boundary
    // of an uncompressed file reads as a shorter, intact rawlog).
    std::size_t cut = static_cast<std::size_t>(fraction * bytes.size());
    std::size_t object = 0;
    while (ends[object] <= cut) ++object;
    const std::size_t begin = object == 0 ? 0 : ends[object - 1];
    if (cut == begin) ++cut;
    SCOPED_TRACE("cut at " + std::to_string(cut) + " of " + std::to_string(bytes.size()) +
                 " bytes, object " + std::to_string(object));
    const std::string cut_path =
        writeFile("cut_" + std::to_string(cut) + ".rawlog", bytes.substr(0, cut));
    expectRejectedAtEntry(cut_path, static_cast<long>(object), fastOptions());
  }
}

TEST(LaserScanMapBuilderRawlog, TruncatedSenaRawlogIsRejected) {
  if (!fs::exists(kSenaRawlog)) GTEST_SKIP() << "mrpt-common is not installed: no " << kSenaRawlog;
  const std::string bytes = readBytes(kSenaRawlog);
  for (const double fraction : {0.2, 0.4, 0.6, 0.8, 0.95}) {
    SCOPED_TRACE("SENA cut to " + std::to_string(fraction));
    const std::string cut_path =
        writeFile("sena_" + std::to_string(static_cast<int>(100 * fraction)) + ".rawlog",
                  bytes.substr(0, static_cast<std::size_t>(fraction * bytes.size())));
    expectRejectedAtEntry(cut_path, -1, fastOptions());
  }
}

TEST(LaserScanMapBuilderRawlog, MissingRawlogNamesTheFile) {
  const std::string path = (tempDir() / "no_such.rawlog").string();
  try {
    LaserScanMapBuilder::fromRawlog(path, fastOptions());
    ADD_FAILURE() << "no exception";
  } catch (const InputFileError& e) {
    EXPECT_EQ(e.file(), path);
  }
}

}  // namespace
}  // namespace cinechaser
