#pragma once
// The run as an MRPT 3D scene (mrpt::opengl::COpenGLScene, SceneViewer3D opens it): the world as
// a point cloud of voxel surfaces, the target's and the drone's paths, lines of sight and camera
// frustums at intervals, and the corridor boxes of replans at intervals.
#include <cinechaser/core/CameraModel.h>
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/opengl/COpenGLScene.h>

#include <string>

namespace cinechaser {

/// File written when [output] scene3d = true.
inline constexpr const char* kRunSceneFile = "run.3Dscene";

/// Names of the scene's objects (mrpt::opengl::CRenderizable::getName()).
inline constexpr const char* kSceneWorld = "world";                  ///< CPointCloudColoured
inline constexpr const char* kSceneGround = "ground";                ///< CGridPlaneXY
inline constexpr const char* kSceneTargetPath = "target_path";       ///< CSetOfLines
inline constexpr const char* kSceneDronePath = "drone_path";         ///< CSetOfLines
inline constexpr const char* kSceneLinesOfSight = "lines_of_sight";  ///< CSetOfLines, one a stamp
inline constexpr const char* kSceneBlockedLines = "blocked_lines_of_sight";  ///< CSetOfLines
inline constexpr const char* kSceneFrustums = "camera_frustums";  ///< CSetOfObjects of CFrustum
inline constexpr const char* kSceneCorridors = "corridors";       ///< CSetOfObjects of CBox

/// What goes into the scene and how often.
struct RunSceneOptions {
  double stamp_period_s = 2.0;     ///< [s] between lines of sight (and camera frustums)
  double corridor_period_s = 5.0;  ///< [s] between replans whose corridor boxes are drawn
  double max_voxel_size = 0.2;     ///< [m] the world's cloud is of voxels at least this coarse
  double floor_fraction = 0.9;     ///< [-] occupied fraction from which a grid layer is floor
};

/// The stamps of a run: the first sample, then the first at least `period` after the last one.
std::vector<std::size_t> stampSamples(const RunRecord& run, double period);

/// The scene of `run`: in the main viewport, the objects named above (`grid` may be null: no
/// world cloud). Lines of sight go from the drone to the aim point; corridors are drawn for the
/// adopted replans, the first at least `corridor_period_s` after the last one drawn.
mrpt::opengl::COpenGLScene::Ptr buildRunScene(const RunRecord& run, const OccupancyGrid* grid,
                                              const CameraOptions& camera,
                                              const RunSceneOptions& options = {});

/// Saves `scene` (MRPT serialization, gzip) to `path` atomically; throws std::runtime_error.
void writeRunScene(const std::string& path, const mrpt::opengl::COpenGLScene& scene);

}  // namespace cinechaser
