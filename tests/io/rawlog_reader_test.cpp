// RawlogReader on untrusted files: length and count fields that ask for more memory than the
// file could hold are refused before MRPT allocates; real rawlogs read as MRPT reads them.
#include <cinechaser/io/InputFileError.h>
#include <cinechaser/io/RawlogReader.h>
#include <gtest/gtest.h>
#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileOutputStream.h>
#include <mrpt/io/CMemoryStream.h>
#include <mrpt/maps/CSimplePointsMap.h>
#include <mrpt/obs/CObservationRobotPose.h>
#include <mrpt/obs/CRawlog.h>
#include <mrpt/serialization/CArchive.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "IoTestUtil.h"
#include "ScratchFiles.h"

namespace cinechaser {
namespace {

using testing::TempDir;

/// [kB] peak resident memory a rejected hostile file may cost (the test process included)
constexpr long kMaxPeakRssKb = 250 * 1024;

struct ChildRead {
  int status = -1;       ///< 0: InputFileError, 2: accepted, 3: another exception, 128+n: signal n
  long peak_rss_kb = 0;  ///< the child's ru_maxrss
  std::string message;   ///< what() of the exception
};

/// Reads every entry of `path` in a child process (so that its memory is measured alone and
/// a runaway allocation cannot hurt the test process), with a safety net of 6 GB more address
/// space than the child starts with.
ChildRead readInChild(const std::string& path) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    long vm_pages = 0;
    std::ifstream("/proc/self/statm") >> vm_pages;
    const rlim_t cap = static_cast<rlim_t>(vm_pages) * ::sysconf(_SC_PAGESIZE) + (rlim_t{6} << 30);
    const rlimit lim{cap, cap};
    ::setrlimit(RLIMIT_AS, &lim);
    std::string msg;
    int code = 0;
    try {
      RawlogReader reader(path);
      RawlogReader::Entry e;
      while (reader.next(e)) {
      }
      code = 2;
    } catch (const InputFileError& err) {
      msg = err.what();
    } catch (const std::exception& err) {
      msg = err.what();
      code = 3;
    }
    if (::write(fds[1], msg.data(), msg.size()) < 0) code = 4;
    ::_exit(code);
  }
  ::close(fds[1]);
  ChildRead r;
  char buf[4096];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0) r.message.append(buf, static_cast<size_t>(n));
  ::close(fds[0]);
  int status = 0;
  rusage ru{};
  ::wait4(pid, &status, 0, &ru);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.peak_rss_kb = ru.ru_maxrss;
  return r;
}

/// `obj` serialized as a one-object rawlog (MRPT's format: a class-name header, a version
/// byte, the object's data).
std::string serialized(const mrpt::serialization::CSerializable& obj) {
  mrpt::io::CMemoryStream mem;
  auto arch = mrpt::serialization::archiveFrom(mem);
  arch << obj;
  return std::string(static_cast<const char*>(mem.getRawBufferData()), mem.getTotalBytesCount());
}

/// Offset of the first data byte of the object of class `name` in `bytes`.
std::size_t dataOffset(const std::string& bytes, const std::string& name) {
  const auto at = bytes.find(name);
  if (at == std::string::npos) throw std::runtime_error("class " + name + " not found");
  return at + name.size() + 1;  // the version byte
}

std::uint32_t readU32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

void writeU32(std::string& bytes, std::size_t at, std::uint32_t v) {
  std::memcpy(bytes.data() + at, &v, 4);
}

void expectRefusedCheaply(const std::string& path, const std::string& asked) {
  const ChildRead r = readInChild(path);
  EXPECT_EQ(r.status, 0) << "2: accepted, 3: another exception, >128: killed; " << r.message;
  EXPECT_NE(r.message.find(path + "', entry 0: the object asks for " + asked), std::string::npos)
      << r.message;
  EXPECT_NE(r.message.find("left in the file (a damaged length or count field?)"),
            std::string::npos)
      << r.message;
  EXPECT_LT(r.peak_rss_kb, kMaxPeakRssKb) << r.message;
}

const std::string kFinding =
    std::string(CINECHASER_SOURCE_DIR) + "/fuzz/regressions/rawlog/oom-huge-string-length.rawlog";

// The fuzzer's finding: a 577-byte rawlog whose sensor label claims 0x72727206 characters.
TEST(RawlogReaderHostile, DamagedStringLengthIsRefusedBeforeMrptAllocates) {
  if (!std::filesystem::exists(kFinding)) GTEST_SKIP() << "missing " << kFinding;
  expectRefusedCheaply(kFinding, "1.92 GB");
}

// The same file with the length at its maximum, 0xffffffff (4.29 GB asked).
TEST(RawlogReaderHostile, LargestStringLengthIsRefused) {
  if (!std::filesystem::exists(kFinding)) GTEST_SKIP() << "missing " << kFinding;
  std::string bytes = test::readBytes(kFinding);
  ASSERT_EQ(bytes.size(), 577u);
  constexpr std::size_t kLengthAt = 0x163;  // after the pose PDF's end-of-object byte 0x88
  ASSERT_EQ(readU32(bytes, kLengthAt), 0x72727206u);
  writeU32(bytes, kLengthAt, 0xffffffffu);
  TempDir d;
  const std::string p = test::writeBytes(d.path(), "ff.rawlog", bytes);
  expectRefusedCheaply(p, "4.29 GB");
}

// A CRawlog stored inside a rawlog whose object count is damaged: MRPT sizes a vector of
// 16-byte pointers from it (0x0C000000 → 3.2 GB, 0x70000000 → 30 GB).
TEST(RawlogReaderHostile, NestedRawlogCountIsRefused) {
  mrpt::obs::CRawlog inner;
  auto obs = mrpt::obs::CObservationRobotPose::Create();
  obs->sensorLabel = "target";
  inner.insert(obs);
  std::string bytes = serialized(inner);
  const std::size_t count_at = dataOffset(bytes, "mrpt::obs::CRawlog");
  ASSERT_EQ(readU32(bytes, count_at), 1u);
  TempDir d;
  writeU32(bytes, count_at, 0x0C000000u);
  expectRefusedCheaply(test::writeBytes(d.path(), "c.rawlog", bytes), "3.22 GB");
  writeU32(bytes, count_at, 0x70000000u);
  expectRefusedCheaply(test::writeBytes(d.path(), "7.rawlog", bytes), "30.1 GB");
}

// A points map whose point count is damaged: MRPT's aligned coordinate vectors
// (mrpt::aligned_malloc, not operator new) are sized from it.
TEST(RawlogReaderHostile, PointsMapCountIsRefused) {
  mrpt::maps::CSimplePointsMap map;
  map.insertPoint(1, 2, 3);
  std::string bytes = serialized(map);
  const std::size_t count_at = dataOffset(bytes, "mrpt::maps::CSimplePointsMap");
  ASSERT_EQ(readU32(bytes, count_at), 1u);
  writeU32(bytes, count_at, 0x04000000u);  // 64 M points, 268 MB per coordinate
  TempDir d;
  expectRefusedCheaply(test::writeBytes(d.path(), "pts.rawlog", bytes), "268 MB");
}

// An honest object larger than the allowance floor still loads.
TEST(RawlogReaderHostile, LargeHonestObjectsStillLoad) {
  auto obs = mrpt::obs::CObservationRobotPose::Create();
  obs->sensorLabel = std::string(std::size_t{24} << 20, 'x');  // 25 MB, above the 16.8 MB floor
  TempDir d;
  const std::string p = test::writeBytes(d.path(), "big.rawlog", serialized(*obs));
  RawlogReader reader(p);
  RawlogReader::Entry e;
  ASSERT_TRUE(reader.next(e));
  ASSERT_TRUE(e.observation);
  EXPECT_EQ(e.observation->sensorLabel.size(), std::size_t{24} << 20);
  EXPECT_FALSE(reader.next(e));
}

TEST(RawlogReaderHostile, AllowanceGrowsWithTheBytesLeft) {
  EXPECT_EQ(RawlogReader::objectMemoryLimit(0), RawlogReader::kObjectMemoryFloor);
  EXPECT_EQ(RawlogReader::objectMemoryLimit(1000),
            RawlogReader::kObjectMemoryFloor + 1000 * RawlogReader::kObjectMemoryPerByte);
  EXPECT_EQ(RawlogReader::objectMemoryLimit(std::uint64_t{1} << 40),
            RawlogReader::kObjectMemoryMax);
}

/// Serialized bytes of an object, "" for null.
std::string bytesOf(const mrpt::serialization::CSerializable::Ptr& p) {
  return p ? serialized(*p) : std::string();
}

// Every rawlog of MRPT's datasets reads under the allocation budget exactly as MRPT's own
// archive reads it without one: the same objects, down to their serialized bytes, and the same
// place where a file that MRPT cannot read either stops.
TEST(RawlogReaderOnMrptDatasets, ReadLikeMrptDownToTheBytes) {
  const std::string dir = "/usr/share/mrpt/datasets";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << "mrpt-common datasets not installed";
  std::size_t files = 0, objects = 0;
  for (const auto& f : std::filesystem::recursive_directory_iterator(dir)) {
    if (f.path().extension() != ".rawlog") continue;
    SCOPED_TRACE(f.path().string());
    RawlogReader reader(f.path().string());  // registers the classes MRPT's archive needs too
    std::vector<std::string> ref;            // MRPT's objects in file order
    bool ref_complete = true;
    {
      mrpt::io::CFileGZInputStream in(f.path().string());
      auto arch = mrpt::serialization::archiveFrom(in);
      for (;;) {
        try {
          ref.push_back(bytesOf(arch.ReadObject()));
        } catch (const std::exception&) {  // MRPT's end of file is an exception too
          ref_complete = in.getPosition() >= in.getTotalBytesCount();
          break;
        }
      }
    }
    RawlogReader::Entry e;
    bool ours_complete = true;
    std::size_t frame_from = 0;
    for (;;) {
      try {
        if (!reader.next(e)) break;
      } catch (const InputFileError& err) {
        ours_complete = false;
        EXPECT_EQ(err.index(), ref.size()) << err.what();  // where MRPT stopped
        break;
      }
      ASSERT_LT(e.index, ref.size());
      if (e.observation) {
        EXPECT_EQ(bytesOf(e.observation), ref[e.index]);
      }
      if (e.actions) {
        EXPECT_EQ(bytesOf(e.actions), ref[e.index]);
      }
      if (e.frame) {
        frame_from = e.actions ? e.index + 1 : e.index;
        const auto it = std::find(ref.begin() + static_cast<std::ptrdiff_t>(frame_from), ref.end(),
                                  bytesOf(e.frame));
        EXPECT_NE(it, ref.end()) << "entry " << e.index << ": its frame is not MRPT's";
      }
    }
    EXPECT_EQ(ours_complete, ref_complete);
    if (ours_complete) {
      EXPECT_EQ(reader.objectsRead(), ref.size());
    }
    objects += ref.size();
    ++files;
  }
  EXPECT_GE(files, 10u);
  EXPECT_GT(objects, 1000u);
}

}  // namespace
}  // namespace cinechaser
