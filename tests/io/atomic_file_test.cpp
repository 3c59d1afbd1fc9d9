#include <cinechaser/io/AtomicFile.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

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

namespace fs = std::filesystem;

// The pid of a process that has exited and been reaped.
long deadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return static_cast<long>(child);
}

TEST(WriteFolderAtomically, RefusesNamesThatLeaveTheOutputFolder) {
  TempDir dir;
  const std::string out = dir.file("out");
  testing::writeText(dir.file("victim.txt"), "keep me");
  fs::create_directories(dir.file("absolute"));
  testing::writeText(dir.file("absolute/keep.txt"), "keep me too");
  bool wrote = false;
  const auto write = [&](const std::string&) { wrote = true; };
  for (const std::string& name :
       std::vector<std::string>{"", ".", "..", "../victim", "a/b", dir.file("absolute"), ".hidden",
                                "x\ny", std::string(300, 'a')}) {
    EXPECT_THROW(writeFolderAtomically(out, name, write), std::invalid_argument) << name;
    EXPECT_FALSE(runNameProblem(name).empty()) << name;
  }
  EXPECT_FALSE(wrote);
  EXPECT_EQ(testing::readText(dir.file("victim.txt")), "keep me");
  EXPECT_EQ(testing::readText(dir.file("absolute/keep.txt")), "keep me too");
  for (const std::string name : {"A_w_v1", "run.v2", "1", "2024", "nan", "A_w_v0.5"})
    EXPECT_EQ(runNameProblem(name), "") << name;
}

TEST(WriteFolderAtomically, ReplacesAPreviousRunAndKeepsItWhenTheNewOneFails) {
  TempDir dir;
  const std::string out = dir.file("out");
  writeFolderAtomically(
      out, "run", [](const std::string& d) { testing::writeText(d + "/metrics.json", "old"); });
  EXPECT_THROW(writeFolderAtomically(out, "run",
                                     [](const std::string& d) {
                                       testing::writeText(d + "/metrics.json", "half");
                                       throw std::runtime_error("disk full");
                                     }),
               std::runtime_error);
  EXPECT_EQ(testing::readText(out + "/run/metrics.json"), "old");
  writeFolderAtomically(
      out, "run", [](const std::string& d) { testing::writeText(d + "/metrics.json", "new"); });
  EXPECT_EQ(testing::readText(out + "/run/metrics.json"), "new");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(out)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"run"});
}

TEST(WriteFolderAtomically, CleansWhatDeadProcessesLeftAndRecoversAnInterruptedReplace) {
  TempDir dir;
  const std::string out = dir.file("out");
  const std::string dead = std::to_string(deadPid());
  const std::string live = std::to_string(::getppid());
  fs::create_directories(out + "/a.tmp-" + dead);  // an interrupted write
  fs::create_directories(out + "/b.old-" + dead);  // a replace interrupted between renames
  testing::writeText(out + "/b.old-" + dead + "/metrics.json", "b's complete run");
  fs::create_directories(out + "/c");  // a replace interrupted after both
  fs::create_directories(out + "/c.old-" + dead);
  fs::create_directories(out + "/d.tmp-" + live);  // another live process is writing
  testing::writeText(out + "/metrics.json.tmp-" + dead, "x");
  writeFolderAtomically(out, "run", [](const std::string&) {});
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(out)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"b", "c", "d.tmp-" + live, "run"}));
  EXPECT_EQ(testing::readText(out + "/b/metrics.json"), "b's complete run");
}

TEST(WriteFolderAtomically, OutputFolderUnderAFileIsFoundBeforeTheRun) {
  TempDir dir;
  testing::writeText(dir.file("file"), "x");
  try {
    requireWritableFolder(dir.file("file/out"));
    ADD_FAILURE() << "no error for a folder under a file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.file("file/out")), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(requireWritableFolder(dir.file("new/sub")));
  EXPECT_FALSE(fs::exists(dir.file("new"))) << "the check must leave nothing behind";
}

TEST(WriteFolderAtomically, ReadOnlyOutputFolderIsFoundBeforeTheRun) {
  if (::geteuid() == 0) GTEST_SKIP() << "root can write into a read-only folder";
  TempDir dir;
  const std::string out = dir.file("ro");
  fs::create_directories(out);
  ::chmod(out.c_str(), 0555);
  try {
    requireWritableFolder(out);
    ADD_FAILURE() << "no error for a read-only folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(out), std::string::npos) << e.what();
  }
  ::chmod(out.c_str(), 0755);
  EXPECT_NO_THROW(requireWritableFolder(out));
}

}  // namespace
}  // namespace cinechaser
