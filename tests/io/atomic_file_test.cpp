#include <cinechaser/io/AtomicFile.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include "IoTestUtil.h"

namespace cinechaser {
namespace {

using testing::readText;
using testing::TempDir;

TEST(AtomicFile, WritesCompleteFileAndLeavesNoTemporary) {
  TempDir dir;
  const std::string path = dir.file("out.txt");
  const std::string bytes(100000, 'x');
  writeFileAtomic(path, bytes);
  EXPECT_EQ(readText(path), bytes);
  EXPECT_EQ(dir.list(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  TempDir dir;
  const std::string path = dir.file("out.txt");
  writeFileAtomic(path, "old contents that are longer");
  writeFileAtomic(path, "new");
  EXPECT_EQ(readText(path), "new");
  EXPECT_EQ(dir.list(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, TemporaryNameIsPathDotTmpDashPid) {
  AtomicFile f("/some/dir/metrics.json");
  EXPECT_EQ(f.tempPath(), "/some/dir/metrics.json.tmp-" + std::to_string(::getpid()));
  EXPECT_FALSE(f.committed());
}

TEST(AtomicFile, ExceptionBeforeCommitRemovesTemporaryAndKeepsOldFile) {
  TempDir dir;
  const std::string path = dir.file("out.txt");
  writeFileAtomic(path, "previous");
  try {
    AtomicFile f(path);
    testing::writeText(f.tempPath(), "half writ");
    ASSERT_EQ(dir.list().size(), 2u);  // the temporary exists while writing
    throw std::runtime_error("simulated failure while writing");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(readText(path), "previous");
  EXPECT_EQ(dir.list(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, MissingFolderThrowsAndCreatesNothing) {
  TempDir dir;
  EXPECT_THROW(writeFileAtomic(dir.file("no_such_dir/out.txt"), "x"), std::runtime_error);
  EXPECT_TRUE(dir.list().empty());
}

TEST(AtomicFile, CommitWithoutTemporaryThrows) {
  TempDir dir;
  AtomicFile f(dir.file("out.txt"));
  EXPECT_THROW(f.commit(), std::runtime_error);
  EXPECT_TRUE(dir.list().empty());
}

TEST(AtomicFile, DoubleCommitIsALogicError) {
  TempDir dir;
  AtomicFile f(dir.file("out.txt"));
  testing::writeText(f.tempPath(), "abc");
  f.commit();
  EXPECT_TRUE(f.committed());
  EXPECT_THROW(f.commit(), std::logic_error);
  EXPECT_EQ(readText(dir.file("out.txt")), "abc");
}

TEST(AtomicFile, EmptyPathIsInvalid) { EXPECT_THROW(AtomicFile(""), std::invalid_argument); }

}  // namespace
}  // namespace cinechaser
