#include <cinechaser/io/AtomicFile.h>
#include <cinechaser/report/Figures.h>
#include <cinechaser/report/RunScene.h>
#include <mrpt/opengl/CBox.h>
#include <mrpt/opengl/CFrustum.h>
#include <mrpt/opengl/CGridPlaneXY.h>
#include <mrpt/opengl/CPointCloudColoured.h>
#include <mrpt/opengl/CSetOfLines.h>
#include <mrpt/opengl/CSetOfObjects.h>
#include <mrpt/poses/CPose3D.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;
using mrpt::opengl::CSetOfLines;

// The grid's occupied voxels, merged into blocks of `c`^3 cells, without the floor layers: the
// blocks with a free face neighbour, as a cloud coloured by height.
mrpt::opengl::CPointCloudColoured::Ptr worldCloud(const OccupancyGrid& grid,
                                                  const RunSceneOptions& opt) {
  const GridGeometry& g = grid.geometry();
  const int c = std::max(1, static_cast<int>(std::floor(opt.max_voxel_size / g.resolution + 1e-9)));
  const std::vector<bool> floor = floorLayers(grid, opt.floor_fraction);
  const int nx = (g.nx + c - 1) / c, ny = (g.ny + c - 1) / c, nz = (g.nz + c - 1) / c;
  std::vector<std::uint8_t> block(static_cast<std::size_t>(nx) * ny * nz, 0);
  const auto bi = [&](int i, int j, int k) {
    return i + static_cast<std::size_t>(nx) * (j + ny * k);
  };
  for (int k = 0; k < g.nz; ++k) {
    if (floor[k]) continue;
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (grid.occupied(i, j, k)) block[bi(i / c, j / c, k / c)] = 1;
  }
  const auto filled = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz && block[bi(i, j, k)];
  };
  const double size = c * g.resolution, z_top = g.max().z;
  auto cloud = mrpt::opengl::CPointCloudColoured::Create();
  cloud->setName(kSceneWorld);
  cloud->setPointSize(3.0f);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        if (!block[bi(i, j, k)]) continue;
        if (filled(i - 1, j, k) && filled(i + 1, j, k) && filled(i, j - 1, k) &&
            filled(i, j + 1, k) && filled(i, j, k - 1) && filled(i, j, k + 1))
          continue;
        const double x = g.min.x + (i + 0.5) * size, y = g.min.y + (j + 0.5) * size,
                     z = g.min.z + (k + 0.5) * size;
        const float h = static_cast<float>(std::clamp((z - g.min.z) / (z_top - g.min.z), 0.0, 1.0));
        cloud->push_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z),
                         0.35f + 0.5f * h, 0.45f + 0.4f * h, 0.75f - 0.3f * h);
      }
  return cloud;
}

CSetOfLines::Ptr lines(const char* name, const mrpt::img::TColor& colour, float width) {
  auto l = CSetOfLines::Create();
  l->setName(name);
  l->setColor_u8(colour);
  l->setLineWidth(width);
  return l;
}

}  // namespace

std::vector<std::size_t> stampSamples(const RunRecord& run, double period) {
  std::vector<std::size_t> out;
  double next = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < run.samples.size(); ++i) {
    if (run.samples[i].t + 1e-9 < next) continue;
    out.push_back(i);
    next = run.samples[i].t + period;
  }
  return out;
}

mrpt::opengl::COpenGLScene::Ptr buildRunScene(const RunRecord& run, const OccupancyGrid* grid,
                                              const CameraOptions& camera,
                                              const RunSceneOptions& opt) {
  if (!(opt.stamp_period_s > 0) || !(opt.corridor_period_s > 0) || !(opt.max_voxel_size > 0))
    throw std::invalid_argument("buildRunScene: periods and voxel size must be > 0");
  auto scene = mrpt::opengl::COpenGLScene::Create();
  if (grid != nullptr && !grid->geometry().empty()) {
    scene->insert(worldCloud(*grid, opt));
    const GridGeometry& g = grid->geometry();
    auto ground = mrpt::opengl::CGridPlaneXY::Create(
        static_cast<float>(g.min.x), static_cast<float>(g.max().x), static_cast<float>(g.min.y),
        static_cast<float>(g.max().y), static_cast<float>(g.min.z), 1.0f);
    ground->setName(kSceneGround);
    ground->setColor_u8(mrpt::img::TColor(150, 150, 150));
    scene->insert(ground);
  }
  auto target = lines(kSceneTargetPath, mrpt::img::TColor(215, 40, 40), 2.0f);
  auto drone = lines(kSceneDronePath, mrpt::img::TColor(0, 60, 150), 2.0f);
  for (std::size_t i = 1; i < run.samples.size(); ++i) {
    target->appendLine(run.samples[i - 1].target, run.samples[i].target);
    drone->appendLine(run.samples[i - 1].chaser, run.samples[i].chaser);
  }
  scene->insert(target);
  scene->insert(drone);

  auto free_los = lines(kSceneLinesOfSight, mrpt::img::TColor(120, 120, 120), 1.0f);
  auto blocked_los = lines(kSceneBlockedLines, mrpt::img::TColor(200, 0, 200), 1.5f);
  auto frustums = mrpt::opengl::CSetOfObjects::Create();
  frustums->setName(kSceneFrustums);
  for (const std::size_t i : stampSamples(run, opt.stamp_period_s)) {
    const RunSample& s = run.samples[i];
    (s.line_of_sight_free ? free_los : blocked_los)->appendLine(s.chaser, s.aim);
    auto f = mrpt::opengl::CFrustum::Create(
        0.05f, 1.0f, static_cast<float>(camera.hfov * 180 / M_PI),
        static_cast<float>(camera.vfov * 180 / M_PI), 1.0f, true, false);
    f->setPose(mrpt::poses::CPose3D(s.chaser.x, s.chaser.y, s.chaser.z, s.yaw, s.pitch, 0));
    f->setColor_u8(mrpt::img::TColor(0, 150, 255));
    frustums->insert(f);
  }
  scene->insert(free_los);
  scene->insert(blocked_los);
  scene->insert(frustums);

  auto corridors = mrpt::opengl::CSetOfObjects::Create();
  corridors->setName(kSceneCorridors);
  double next = -std::numeric_limits<double>::infinity();
  for (const ReplanRecord& r : run.replans) {
    if (!r.ok || r.corridors.empty() || r.t + 1e-9 < next) continue;
    next = r.t + opt.corridor_period_s;
    for (const OrientedBox& b : r.corridors) {
      const Eigen::Vector3d& h = b.half_extents;
      auto box = mrpt::opengl::CBox::Create(TPoint3D(-h.x(), -h.y(), -h.z()),
                                            TPoint3D(h.x(), h.y(), h.z()), true, 1.0f);
      mrpt::math::CMatrixDouble44 m = mrpt::math::CMatrixDouble44::Identity();
      for (int a = 0; a < 3; ++a) {
        for (int c = 0; c < 3; ++c) m(a, c) = b.axes(a, c);
        m(a, 3) = b.center(a);
      }
      box->setPose(mrpt::poses::CPose3D(m));
      box->setColor_u8(mrpt::img::TColor(0, 170, 90));
      corridors->insert(box);
    }
  }
  scene->insert(corridors);
  return scene;
}

void writeRunScene(const std::string& path, const mrpt::opengl::COpenGLScene& scene) {
  AtomicFile file(path);
  if (!scene.saveToFile(file.tempPath()))
    throw std::runtime_error("cannot write the 3D scene '" + path + "'");
  file.commit();
}

}  // namespace cinechaser
