// computeVerdict on synthetic records: each rule of failed and degraded, and the exit status.
#include <SyntheticRun.h>
#include <cinechaser/simulation/RunVerdict.h>
#include <gtest/gtest.h>

namespace cinechaser {
namespace {

RunVerdict verdictOf(const RunRecord& run) { return computeVerdict(run, computeMetrics(run)); }

bool mentions(const RunVerdict& v, const std::string& word) {
  return v.summary().find(word) != std::string::npos;
}

TEST(RunVerdict, NormalRunIsOk) {
  const RunVerdict v = verdictOf(testing::syntheticRun());
  EXPECT_EQ(v.level, VerdictLevel::kOk) << v.summary();
  EXPECT_TRUE(v.reasons.empty());
  EXPECT_EQ(v.summary(), "ok");
}

TEST(RunVerdict, NoSamplesOrNoReplansFail) {
  const RunVerdict empty = verdictOf(RunRecord{});
  EXPECT_TRUE(empty.failed());
  EXPECT_TRUE(mentions(empty, "no samples")) << empty.summary();
  RunRecord run = testing::syntheticRun();
  run.replans.clear();
  EXPECT_TRUE(mentions(verdictOf(run), "no replan ran"));
}

TEST(RunVerdict, MoreThanHalfOfTheReplansFailedFails) {
  RunRecord run = testing::syntheticRun();
  for (std::size_t i = 0; i < run.replans.size(); ++i) run.replans[i].ok = i < 4;  // 6 of 10 fail
  const RunVerdict v = verdictOf(run);
  EXPECT_TRUE(v.failed());
  EXPECT_TRUE(mentions(v, "6 of 10 replans failed")) << v.summary();
  for (std::size_t i = 0; i < run.replans.size(); ++i) run.replans[i].ok = i < 7;  // 3 of 10
  const RunVerdict d = verdictOf(run);
  EXPECT_EQ(d.level, VerdictLevel::kDegraded) << d.summary();
  EXPECT_TRUE(mentions(d, "3 of 10 replans failed"));
}

TEST(RunVerdict, DroneThatNeverLeftHoverFails) {
  RunRecord run = testing::syntheticRun();
  for (auto& s : run.samples) s.chaser = {-2, 0.2, 1.5};
  const RunVerdict v = verdictOf(run);
  EXPECT_TRUE(v.failed());
  EXPECT_TRUE(mentions(v, "never left its start")) << v.summary();
  // A target that stays put calls for no move.
  for (auto& s : run.samples) s.target = {0, 0, 0};
  EXPECT_FALSE(mentions(verdictOf(run), "never left its start"));
}

TEST(RunVerdict, TargetNeverInViewFailsAndOftenOutOfViewDegrades) {
  RunRecord run = testing::syntheticRun();
  for (auto& s : run.samples) s.line_of_sight_free = false;
  EXPECT_TRUE(mentions(verdictOf(run), "never in view"));
  run = testing::syntheticRun();
  for (std::size_t i = 0; i < 20; ++i)
    run.samples[i].in_fov = false;  // 23 of 50 samples out of view
  const RunVerdict v = verdictOf(run);
  EXPECT_EQ(v.level, VerdictLevel::kDegraded) << v.summary();
  EXPECT_TRUE(mentions(v, "out of view"));
}

TEST(RunVerdict, CollisionFails) {
  RunRecord run = testing::syntheticRun();
  run.samples[30].phi_chaser = -0.1;
  const RunVerdict v = verdictOf(run);
  EXPECT_TRUE(v.failed());
  EXPECT_TRUE(mentions(v, "1 collision")) << v.summary();
}

TEST(RunVerdict, ExitStatus) {
  EXPECT_EQ(runsExitStatus(3, 0, {}).status, 0);
  EXPECT_TRUE(runsExitStatus(3, 0, {}).message.empty());
  const RunsExitStatus failed = runsExitStatus(3, 0, {"b"});
  EXPECT_EQ(failed.status, 3);
  EXPECT_NE(failed.message.find("1 of 3 run(s) failed"), std::string::npos) << failed.message;
  EXPECT_NE(failed.message.find(" b"), std::string::npos);
  EXPECT_EQ(runsExitStatus(3, 1, {"b"}).status, 2);  // collisions keep their status
  EXPECT_EQ(toString(VerdictLevel::kDegraded), std::string("degraded"));
}

}  // namespace
}  // namespace cinechaser
