#include <cinechaser/report/RunScene.h>
#include <gtest/gtest.h>
#include <mrpt/opengl/CBox.h>
#include <mrpt/opengl/CFrustum.h>
#include <mrpt/opengl/CGridPlaneXY.h>
#include <mrpt/opengl/CPointCloudColoured.h>
#include <mrpt/opengl/CSetOfLines.h>
#include <mrpt/opengl/CSetOfObjects.h>

#include <map>

#include "IoTestUtil.h"
#include "SyntheticRun.h"
#include "TestWorlds.h"

namespace cinechaser {
namespace {

using testing_worlds::Block;

// The synthetic run with two corridor boxes on every adopted replan.
RunRecord runWithCorridors() {
  RunRecord run = testing::syntheticRun(61);  // 6.0 s, replans every 0.5 s
  for (ReplanRecord& r : run.replans) {
    const Eigen::Vector3d a(r.planned.front().x, 0.2, 1.5), b(a.x() + 1, 0.2, 1.5);
    r.corridors = {OrientedBox::aroundSegment(a, b, 0.4),
                   OrientedBox::aroundSegment(b, b + Eigen::Vector3d(0, 1, 0.5), 0.4)};
  }
  return run;
}

TEST(RunScene, StampsArePeriodic) {
  const RunRecord run = testing::syntheticRun(61);
  EXPECT_EQ(stampSamples(run, 2.0), (std::vector<std::size_t>{0, 20, 40, 60}));
  EXPECT_EQ(stampSamples(run, 0.1).size(), 61u);
}

// The scene is saved, loaded back through mrpt::opengl and its objects counted against the run.
TEST(RunScene, LoadsBackWithEveryObject) {
  const auto w = testing_worlds::makeWorld({-4, -3, 0}, {6, 3, 3}, 0.1,
                                           {Block{{1.5, 1.0, 0}, {2.5, 2.0, 2.0}}});
  const RunRecord run = runWithCorridors();
  RunSceneOptions opt;
  opt.stamp_period_s = 2.0;
  opt.corridor_period_s = 2.0;
  testing::TempDir d;
  const std::string path = d.file(kRunSceneFile);
  writeRunScene(path, *buildRunScene(run, &w.collision_grid, CameraOptions{}, opt));

  mrpt::opengl::COpenGLScene scene;
  ASSERT_TRUE(scene.loadFromFile(path));
  const auto vp = scene.getViewport("main");
  ASSERT_TRUE(vp);
  std::map<std::string, mrpt::opengl::CRenderizable::Ptr> by_name;
  for (const auto& o : *vp) by_name[o->getName()] = o;
  EXPECT_EQ(vp->size(), 8u);
  for (const char* n : {kSceneWorld, kSceneGround, kSceneTargetPath, kSceneDronePath,
                        kSceneLinesOfSight, kSceneBlockedLines, kSceneFrustums, kSceneCorridors})
    EXPECT_EQ(by_name.count(n), 1u) << n;

  const auto lines = [&](const char* n) {
    auto l = std::dynamic_pointer_cast<mrpt::opengl::CSetOfLines>(by_name[n]);
    EXPECT_TRUE(l) << n;
    return l ? l->size() : 0;
  };
  EXPECT_EQ(lines(kSceneTargetPath), 60u);
  EXPECT_EQ(lines(kSceneDronePath), 60u);
  // Stamps at samples 0, 20, 40, 60; samples 10..14 are the occluded ones: all four are free.
  EXPECT_EQ(lines(kSceneLinesOfSight), 4u);
  EXPECT_EQ(lines(kSceneBlockedLines), 0u);
  auto frustums = std::dynamic_pointer_cast<mrpt::opengl::CSetOfObjects>(by_name[kSceneFrustums]);
  ASSERT_TRUE(frustums);
  std::size_t n_frustums = 0;
  for (const auto& o : *frustums)
    n_frustums += std::dynamic_pointer_cast<mrpt::opengl::CFrustum>(o) != nullptr;
  EXPECT_EQ(n_frustums, 4u);

  // Adopted replans at 0, 0.5, ... (2.5 s failed); drawn: 0, 2.0, 4.0, 6.0 s, two boxes each.
  auto corridors = std::dynamic_pointer_cast<mrpt::opengl::CSetOfObjects>(by_name[kSceneCorridors]);
  ASSERT_TRUE(corridors);
  std::size_t boxes = 0;
  for (const auto& o : *corridors) {
    auto b = std::dynamic_pointer_cast<mrpt::opengl::CBox>(o);
    ASSERT_TRUE(b);
    ++boxes;
    EXPECT_TRUE(b->isWireframe());
  }
  EXPECT_EQ(boxes, 8u);
  // The first box sits where its OrientedBox is: its pose's origin is the centre.
  const OrientedBox& first = run.replans.front().corridors.front();
  const auto pose = (*corridors->begin())->getPose();
  EXPECT_NEAR(pose.x, first.center.x(), 1e-6);
  EXPECT_NEAR(pose.y, first.center.y(), 1e-6);
  EXPECT_NEAR(pose.z, first.center.z(), 1e-6);

  // The world cloud: surface blocks of 0.2 m of the one obstacle (the floor layer is skipped),
  // all inside the obstacle's box grown by a block.
  auto cloud = std::dynamic_pointer_cast<mrpt::opengl::CPointCloudColoured>(by_name[kSceneWorld]);
  ASSERT_TRUE(cloud);
  EXPECT_GT(cloud->size(), 50u);
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const auto p = cloud->getPoint3Df(i);
    EXPECT_TRUE(p.x >= 1.3 && p.x <= 2.7 && p.y >= 0.8 && p.y <= 2.2 && p.z <= 2.2) << i;
  }
}

TEST(RunScene, WithoutAGridHasNoWorld) {
  const RunRecord run = testing::syntheticRun(11);
  const auto scene = buildRunScene(run, nullptr, CameraOptions{});
  EXPECT_EQ(scene->getViewport("main")->size(), 6u);
  EXPECT_FALSE(scene->getByName(kSceneWorld));
}

}  // namespace
}  // namespace cinechaser
