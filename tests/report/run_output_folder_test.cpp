#include <cinechaser/io/TrajectoryFiles.h>
#include <cinechaser/report/RunOutputFolder.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "IoTestUtil.h"
#include "SyntheticRun.h"

namespace cinechaser {
namespace {

TEST(RunOutputFolder, WritesEveryFileAndNoTemporaries) {
  testing::TempDir d;
  const std::string dir = d.file("out/run1");
  const auto written =
      writeRunOutputFolder(dir, testing::syntheticRun(40), nullptr, FigureOptions{});
  const std::vector<std::string> names = {kMetricsJsonFile, kMetricsCsvFile,  kMetricsMarkdownFile,
                                          kSamplesCsvFile,  kReplansCsvFile,  kRunRawlogFile,
                                          kTopDownPngFile,  kTimePlotsPngFile};
  ASSERT_EQ(written.size(), names.size());
  std::vector<std::string> on_disk;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    on_disk.push_back(e.path().filename().string());
    EXPECT_GT(std::filesystem::file_size(e.path()), 0u) << e.path();
  }
  std::sort(on_disk.begin(), on_disk.end());
  auto sorted = names;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(on_disk, sorted);
  for (std::size_t i = 0; i < names.size(); ++i) EXPECT_EQ(written[i], dir + "/" + names[i]);
  // The rawlog's target observations read back as a trajectory.
  EXPECT_EQ(readTrajectoryRawlog(dir + "/" + kRunRawlogFile, "target_observation").size(), 20u);
}

TEST(RunOutputFolder, RunWithoutSamplesWritesNoFigures) {
  testing::TempDir d;
  RunRecord run;
  run.name = "empty";
  const auto written = writeRunOutputFolder(d.file("o"), run, nullptr, FigureOptions{});
  EXPECT_EQ(written.size(), 6u);
  EXPECT_FALSE(std::filesystem::exists(d.file("o/") + kTimePlotsPngFile));
}

}  // namespace
}  // namespace cinechaser
