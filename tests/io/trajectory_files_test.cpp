#include <cinechaser/io/InputFileError.h>
#include <cinechaser/io/RawlogReader.h>
#include <cinechaser/io/TrajectoryFiles.h>
#include <gtest/gtest.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/io/CMemoryStream.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3DInterpolator.h>
#include <mrpt/serialization/CArchive.h>

#include <filesystem>

#include "IoTestUtil.h"

namespace cinechaser {
namespace {

using testing::TempDir;
using testing::writeText;

constexpr double kTimeTol = 1e-6;  // [s] Clock round trip (100 ns ticks)
constexpr double kPosTol = 1e-12;  // [m] CSV/rawlog doubles are exact
constexpr double kTextTol = 1e-6;  // [m] CPose3DInterpolator text has 6 decimals

/// Runs `f`, expects an InputFileError at `where`/`index` whose text contains `needle`.
template <typename F>
void expectInputError(F&& f, InputFileError::Where where, std::size_t index,
                      const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no InputFileError (expected '" << needle << "')";
  } catch (const InputFileError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_EQ(e.index(), index) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- CSV

TEST(TrajectoryCsv, ReadsColumnsInAnyOrderWithExtras) {
  TempDir d;
  const auto p = d.file("traj.csv");
  writeText(p,
            "# recorded target\nid,z,x,t,y,note\n7,0.5,1.25,10.0,-2,\"a, b\"\r\n8, 0.25 "
            ",1.5,10.5,-2.5,c\n\n");
  const auto pts = readTrajectoryCsv(p);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_NEAR(mrpt::Clock::toDouble(pts[0].stamp), 10.0, kTimeTol);
  EXPECT_NEAR(mrpt::Clock::toDouble(pts[1].stamp), 10.5, kTimeTol);
  EXPECT_NEAR(pts[0].position.x, 1.25, kPosTol);
  EXPECT_NEAR(pts[0].position.y, -2, kPosTol);
  EXPECT_NEAR(pts[0].position.z, 0.5, kPosTol);
  EXPECT_NEAR(pts[1].position.z, 0.25, kPosTol);
}

TEST(TrajectoryCsv, Errors) {
  TempDir d;
  const auto p = d.file("bad.csv");
  using W = InputFileError::Where;
  expectInputError([&] { readTrajectoryCsv(d.file("missing.csv")); }, W::kFile, 0, "cannot open");
  writeText(p, "");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kFile, 0, "empty file");
  writeText(p, "t,x,y\n0,1,2\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 1, "missing column 'z'");
  writeText(p, "T,x,y,z\n0,1,2,3\n");  // names are case-sensitive
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 1, "missing column 't'");
  writeText(p, "t,x,y,z,x\n0,1,2,3,4\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 1, "duplicate column 'x'");
  writeText(p, "t,x,y,z\n0,1,2,3\n1,1,abc,3\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 3, "column 'y': 'abc' is not a number");
  writeText(p, "t,x,y,z\n0,1,2,3\n1,1,2.5e,3\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 3, "is not a number");
  writeText(p, "t,x,y,z\n0,1,2,3\n1,nan,2,3\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 3, "not a finite number");
  writeText(p, "t,x,y,z\n0,1,2,3\n1,1,2,-inf\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 3, "not a finite number");
  writeText(p, "t,x,y,z\n0,1,2,3\n1,1,,3\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 3, "empty field 'y'");
  writeText(p, "t,x,y,z\n0,1,2,3\n1,1,2\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 3, "3 fields, the header has 4");
  writeText(p, "t,x,y,z\n0,1,2,3\n2,1,2,3\n1,1,2,3\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 4, "not after the previous time");
  writeText(p, "t,x,y,z\n0,1,2,3\n0,1,2,3\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 3, "not after the previous time");
  writeText(p, "t,x,y,z\n\n# nothing\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kFile, 0, "no data rows");
  writeText(p, "# only a comment\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kFile, 0, "no header row");
  writeText(p, "t,x,y,z,note\n0,1,2,3,\"open\n");
  expectInputError([&] { readTrajectoryCsv(p); }, W::kLine, 2, "unterminated quoted field");
}

// ---------------------------------------------------------------- CPose3DInterpolator text

TEST(TrajectoryPoseInterpolator, ReadsWhatMrptWrites) {
  TempDir d;
  mrpt::poses::CPose3DInterpolator path;
  for (int i = 0; i < 12; ++i)  // more rows than columns (an old MRPT loader read only 7)
    path.insert(mrpt::Clock::fromDouble(2000 + 0.25 * i),
                mrpt::math::TPose3D(0.5 * i, -0.125 * i, 1, 0.1, 0, 0));
  ASSERT_TRUE(path.saveToTextFile(d.file("path.txt")));
  const auto pts = readTrajectoryPoseInterpolator(d.file("path.txt"));
  ASSERT_EQ(pts.size(), 12u);
  for (int i = 0; i < 12; ++i) {
    EXPECT_NEAR(mrpt::Clock::toDouble(pts[i].stamp), 2000 + 0.25 * i, kTimeTol);
    EXPECT_NEAR(pts[i].position.x, 0.5 * i, kTextTol);
    EXPECT_NEAR(pts[i].position.y, -0.125 * i, kTextTol);
    EXPECT_NEAR(pts[i].position.z, 1, kTextTol);
  }
  // Dispatch by extension picks the same reader for a .txt file.
  EXPECT_EQ(readTrajectoryFile(d.file("path.txt"), "unused").size(), 12u);
}

TEST(TrajectoryPoseInterpolator, Errors) {
  TempDir d;
  const auto p = d.file("bad.txt");
  using W = InputFileError::Where;
  expectInputError([&] { readTrajectoryPoseInterpolator(d.file("missing.txt")); }, W::kFile, 0,
                   "cannot open");
  writeText(p, "");
  expectInputError([&] { readTrajectoryPoseInterpolator(p); }, W::kFile, 0, "empty file");
  writeText(p, "this is not a pose file\n");
  expectInputError([&] { readTrajectoryPoseInterpolator(p); }, W::kFile, 0,
                   "not a CPose3DInterpolator text file");
  writeText(p, "1 2 3 4 5\n2 3 4 5 6\n");
  expectInputError([&] { readTrajectoryPoseInterpolator(p); }, W::kFile, 0,
                   "not a CPose3DInterpolator text file");
  writeText(p, "1 0 0 0 0 0 0\n2 nan 0 0 0 0 0\n");
  expectInputError([&] { readTrajectoryPoseInterpolator(p); }, W::kFile, 0,
                   "pose 2 (in time order): non-finite");
}

// ---------------------------------------------------------------- rawlogs

mrpt::obs::CObservationRobotPose::Ptr robotPoseObs(const std::string& label, double t, double x) {
  auto o = mrpt::obs::CObservationRobotPose::Create();
  o->sensorLabel = label;
  o->timestamp = mrpt::Clock::fromDouble(t);
  o->pose.mean = mrpt::poses::CPose3D(x, 2 * x, 0.5, 0, 0, 0);
  return o;
}

/// Observations-format rawlog bytes: for i < n a "target" pose and an "other" pose
/// (2n objects). `offsets[k]` is where object k starts.
std::vector<uint8_t> observationsRawlog(int n, std::vector<uint64_t>* offsets = nullptr) {
  mrpt::io::CMemoryStream mem;
  auto arch = mrpt::serialization::archiveFrom(mem);
  for (int i = 0; i < n; ++i) {
    if (offsets) offsets->push_back(mem.getPosition());
    arch << *robotPoseObs("target", 100 + 0.1 * i, 0.25 * i);
    if (offsets) offsets->push_back(mem.getPosition());
    arch << *robotPoseObs("other", 100 + 0.1 * i + 0.05, -1);
  }
  const auto* p = static_cast<const uint8_t*>(mem.getRawBufferData());
  return std::vector<uint8_t>(p, p + mem.getTotalBytesCount());
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& b, std::size_t n) {
  testing::writeText(path, std::string(reinterpret_cast<const char*>(b.data()), n));
}

void writeGz(const std::string& path, const std::vector<uint8_t>& b) {
  mrpt::io::CFileGZOutputStream out(path);
  out.Write(b.data(), b.size());
}

TEST(TrajectoryRawlog, ReadsObservationsFormatGzAndPlain) {
  TempDir d;
  const auto bytes = observationsRawlog(20);
  writeGz(d.file("obs.rawlog"), bytes);
  writeBytes(d.file("plain.rawlog"), bytes, bytes.size());
  for (const auto& f : {d.file("obs.rawlog"), d.file("plain.rawlog")}) {
    const auto pts = readTrajectoryRawlog(f, "target");
    ASSERT_EQ(pts.size(), 20u) << f;
    for (int i = 0; i < 20; ++i) {
      EXPECT_NEAR(mrpt::Clock::toDouble(pts[i].stamp), 100 + 0.1 * i, kTimeTol);
      EXPECT_NEAR(pts[i].position.x, 0.25 * i, kPosTol);
      EXPECT_NEAR(pts[i].position.y, 0.5 * i, kPosTol);
      EXPECT_NEAR(pts[i].position.z, 0.5, kPosTol);
    }
  }
  EXPECT_EQ(readTrajectoryFile(d.file("obs.rawlog"), "target").size(), 20u);
}

TEST(TrajectoryRawlog, ReadsSensoryFrameFormat) {
  TempDir d;
  {
    mrpt::io::CFileGZOutputStream out(d.file("sf.rawlog"));
    auto arch = mrpt::serialization::archiveFrom(out);
    for (int i = 0; i < 8; ++i) {
      mrpt::obs::CActionCollection acts;
      mrpt::obs::CSensoryFrame sf;
      sf.insert(robotPoseObs("other", 50 + i, -1));
      sf.insert(robotPoseObs("target", 50 + i + 0.5, i));
      arch << acts << sf;
    }
  }
  RawlogReader reader(d.file("sf.rawlog"));
  RawlogReader::Entry e;
  std::size_t entries = 0;
  while (reader.next(e)) {
    EXPECT_TRUE(e.actions && e.frame && !e.observation);
    EXPECT_EQ(e.index, 2 * entries);
    ++entries;
  }
  EXPECT_EQ(entries, 8u);
  EXPECT_EQ(reader.objectsRead(), 16u);
  const auto pts = readTrajectoryRawlog(d.file("sf.rawlog"), "target");
  ASSERT_EQ(pts.size(), 8u);
  EXPECT_NEAR(pts[7].position.x, 7, kPosTol);
  EXPECT_NEAR(mrpt::Clock::toDouble(pts[7].stamp), 57.5, kTimeTol);
}

TEST(TrajectoryRawlog, EveryTruncationOfAGzipRawlogIsAnError) {
  TempDir d;
  writeGz(d.file("full.rawlog"), observationsRawlog(30));
  const std::string full = testing::readText(d.file("full.rawlog"));
  ASSERT_EQ(readTrajectoryRawlog(d.file("full.rawlog"), "target").size(), 30u);
  int cuts = 0;
  for (std::size_t n = 1; n < full.size(); n += 7, ++cuts) {
    writeText(d.file("cut.rawlog"), full.substr(0, n));
    EXPECT_THROW(readTrajectoryRawlog(d.file("cut.rawlog"), "target"), InputFileError)
        << "cut at " << n;
  }
  EXPECT_GT(cuts, 10);
}

TEST(TrajectoryRawlog, TruncatedPlainRawlogNamesTheEntry) {
  TempDir d;
  std::vector<uint64_t> offsets;
  const auto bytes = observationsRawlog(10, &offsets);
  for (const std::size_t k : {0u, 5u, 19u}) {  // cut inside object k
    writeBytes(d.file("cut.rawlog"), bytes, offsets[k] + 10);
    expectInputError([&] { readTrajectoryRawlog(d.file("cut.rawlog"), "target"); },
                     InputFileError::Where::kEntry, k, "truncated");
  }
  // A cut at an object boundary is a shorter valid file (plain rawlogs have no trailer).
  writeBytes(d.file("cut.rawlog"), bytes, offsets[6]);
  EXPECT_EQ(readTrajectoryRawlog(d.file("cut.rawlog"), "target").size(), 3u);
}

TEST(TrajectoryRawlog, UnknownClassNamesTheEntryAndClass) {
  TempDir d;
  auto bytes = observationsRawlog(4);
  // Rename the class of object 3 ("other" pose): same length, unregistered name.
  const std::string cls = "CObservationRobotPose";
  std::size_t pos = 0;
  for (int k = 0; k <= 3; ++k) {
    pos = std::search(bytes.begin() + pos + (k ? 1 : 0), bytes.end(), cls.begin(), cls.end()) -
          bytes.begin();
    ASSERT_LT(pos, bytes.size());
  }
  bytes[pos + cls.size() - 1] = 'X';
  writeGz(d.file("cls.rawlog"), bytes);
  expectInputError([&] { readTrajectoryRawlog(d.file("cls.rawlog"), "target"); },
                   InputFileError::Where::kEntry, 3, "CObservationRobotPosX");
}

TEST(TrajectoryRawlog, OtherObjectsAreSkippedAndMissingLabelListsTheFoundOnes) {
  TempDir d;
  {
    mrpt::io::CFileGZOutputStream out(d.file("mixed.rawlog"));
    auto arch = mrpt::serialization::archiveFrom(out);
    arch << mrpt::poses::CPose3D(1, 2, 3, 0, 0, 0);  // not an observation: skipped
    arch << *robotPoseObs("gps", 1, 1);
    auto odo = mrpt::obs::CObservationOdometry::Create();
    odo->sensorLabel = "odometry";
    arch << *odo;
  }
  RawlogReader reader(d.file("mixed.rawlog"));
  RawlogReader::Entry e;
  int n = 0;
  while (reader.next(e)) ++n;
  EXPECT_EQ(n, 2);
  EXPECT_EQ(reader.objectsSkipped(), 1u);
  EXPECT_EQ(reader.objectsRead(), 3u);
  expectInputError([&] { readTrajectoryRawlog(d.file("mixed.rawlog"), "target"); },
                   InputFileError::Where::kFile, 0, "CObservationRobotPose labels found: 'gps'");
}

TEST(TrajectoryRawlog, UnsortedStampsAndMissingFile) {
  TempDir d;
  {
    mrpt::io::CFileGZOutputStream out(d.file("unsorted.rawlog"));
    auto arch = mrpt::serialization::archiveFrom(out);
    arch << *robotPoseObs("target", 2, 0) << *robotPoseObs("target", 3, 0)
         << *robotPoseObs("target", 1, 0);
  }
  expectInputError([&] { readTrajectoryRawlog(d.file("unsorted.rawlog"), "target"); },
                   InputFileError::Where::kEntry, 2, "not after the previous time");
  expectInputError([&] { readTrajectoryRawlog(d.file("missing.rawlog"), "target"); },
                   InputFileError::Where::kFile, 0, "cannot open");
  writeText(d.file("empty.rawlog"), "");
  expectInputError([&] { readTrajectoryRawlog(d.file("empty.rawlog"), "target"); },
                   InputFileError::Where::kFile, 0, "empty file");
}

}  // namespace
}  // namespace cinechaser

namespace cinechaser {
namespace {

/// MRPT's shipped datasets (Debian package mrpt-common) read to a clean end.
TEST(RawlogReaderOnMrptDatasets, ShippedRawlogsReadToTheEnd) {
  const std::string dir = "/usr/share/mrpt/datasets/";
  const std::string sena = dir + "2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog";
  if (!std::filesystem::exists(sena))
    GTEST_SKIP() << "mrpt-common datasets not installed (" << sena << ")";
  {
    RawlogReader reader(sena);
    RawlogReader::Entry e;
    std::size_t frames = 0, with_actions = 0;
    while (reader.next(e)) {
      ASSERT_TRUE(e.frame && !e.observation) << "entry " << e.index;
      ++frames;
      with_actions += e.actions != nullptr;
    }
    EXPECT_EQ(frames, 225u);  // the first frame has no action before it
    EXPECT_EQ(with_actions, 224u);
    EXPECT_EQ(reader.objectsRead(), 449u);
    EXPECT_EQ(reader.objectsSkipped(), 0u);
  }
  // Ends with an unpaired action collection: dropped, not an error.
  const std::string kf = dir + "kf-slam_demo.rawlog";
  if (std::filesystem::exists(kf)) {
    RawlogReader reader(kf);
    RawlogReader::Entry e;
    std::size_t objects = 0;
    while (reader.next(e)) objects += e.actions ? 2 : 1;
    EXPECT_EQ(reader.objectsSkipped(), 1u);
    EXPECT_EQ(reader.objectsRead(), objects + 1);
  }
  // An observations-format dataset.
  const std::string rtk = dir + "test_rtk_path.rawlog";
  if (std::filesystem::exists(rtk)) {
    RawlogReader reader(rtk);
    RawlogReader::Entry e;
    std::size_t n = 0;
    while (reader.next(e)) n += e.observation != nullptr;
    EXPECT_EQ(n, 692u);
  }
}

}  // namespace
}  // namespace cinechaser
