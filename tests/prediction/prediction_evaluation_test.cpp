// The real-motion evaluation: via-point placement, ADE/FDE bookkeeping, and the SENA rawlog.
#include <cinechaser/prediction/PredictionEvaluation.h>
#include <cinechaser/world/LaserScanMapBuilder.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "TestWorld.h"

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;

constexpr double kTol = 1e-6;  // [m]
// [m] 6 % of the 1 m observed step: g is rarely a whole number of steps ahead, and eq. (1)'s
// second differences then stretch the whole chain, the fitted points included (doc/prediction.md).
constexpr double kSpacingTol = 6e-2;
const char* kSenaRawlog =
    "/usr/share/mrpt/datasets/2006-01ENE-21-SENA_Telecom Faculty_one_loop_only.rawlog";

// 10 Hz along +x for 6 m at 1 m/s, then along +y for 6 m.
TimedPoints lPath() {
  TimedPoints p;
  const Timestamp t0 = timestampFromSeconds(100.0);
  for (int i = 0; i <= 120; ++i) {
    const double s = 0.1 * i;
    p.push_back({addSeconds(t0, s), s <= 6 ? TPoint3D(s, 0, 0.5) : TPoint3D(6, s - 6, 0.5)});
  }
  return p;
}

TEST(PlaceViaPoints, AtTheTurnEverySpacingAndAtTheEnd) {
  const auto via = placeViaPoints(lPath(), 4.0, 45.0);
  // x = 4 (spacing), the turn shortly after the corner (heading over 0.5 m chords), y = ..., the
  // end.
  ASSERT_GE(via.size(), 3u);
  EXPECT_NEAR(via[0].x, 4.0, kTol);
  EXPECT_NEAR(via[0].y, 0.0, kTol);
  EXPECT_NEAR(via[1].x, 6.0, kTol);
  EXPECT_GT(via[1].y, 0.0);
  EXPECT_LT(via[1].y, 0.6);
  EXPECT_NEAR((via.back() - TPoint3D(6, 6, 0.5)).norm(), 0.0, kTol);
}

TEST(EvaluatePredictions, ExactOnAStraightConstantSpeedPath) {
  const Esdf esdf = test::makeWorld({-1, -1, 0}, {14, 2, 1}, 0.1, {});
  TimedPoints path =
      test::lineObservations(timestampFromSeconds(100.0), {0, 0, 0.5}, {1, 0, 0}, 121, 0.1);
  PredictionOptions opt;
  opt.planar = true;
  PredictionEvaluationOptions eval;
  const auto res =
      evaluatePredictions(path, placeViaPoints(path, 4.0, 45.0), esdf, opt, eval, {1, 2, 4});
  EXPECT_GT(res.predictions, 10u);
  for (const auto& row : res.rows) {
    if (row.subset != "all") continue;
    EXPECT_GT(row.cases, 5u);
    EXPECT_NEAR(row.ade, 0.0, kSpacingTol) << row.horizon;
    EXPECT_NEAR(row.fde, 0.0, kSpacingTol) << row.horizon;
    EXPECT_NEAR(row.ade_cv, 0.0, kTol) << row.horizon;
  }
  EXPECT_THROW(evaluatePredictions(path, {}, esdf, opt, eval, {5.0}), std::invalid_argument);
}

TEST(SenaRawlog, MapPathAndForecastBeatConstantVelocityAt4s) {
  if (!std::filesystem::exists(kSenaRawlog))
    GTEST_SKIP() << "mrpt-common is not installed: no " << kSenaRawlog;
  LaserScanMapOptions map_opt;
  map_opt.wall_top = 0.6;  // few layers: the test needs the plan view only
  const auto builder = LaserScanMapBuilder::fromRawlog(kSenaRawlog, map_opt);
  EXPECT_EQ(builder.stats().rawlog_entries, 224u);
  EXPECT_EQ(builder.stats().scans, 224u);
  EXPECT_GT(builder.stats().icp_accepted, 200u);
  const OccupancyGrid grid = builder.grid();
  const Esdf esdf = Esdf::compute(grid);
  TimedPoints path = builder.path();
  for (auto& p : path) p.position.z = 0.3;
  for (const auto& p : path)
    EXPECT_GT(esdf.distance(p.position), 0.0) << "the robot drove through a wall";
  PredictionOptions opt;
  opt.planar = true;
  const PredictionEvaluationOptions eval;
  const auto res = evaluatePredictions(path, placeViaPoints(path, ViaPointPlacementOptions()), esdf,
                                       opt, eval, {4.0});
  ASSERT_EQ(res.rows.front().subset, "all");
  EXPECT_GT(res.rows.front().cases, 50u);
  EXPECT_LT(res.rows.front().ade, res.rows.front().ade_cv);
  EXPECT_LT(res.rows.front().fde, res.rows.front().fde_cv);
}

}  // namespace
}  // namespace cinechaser
