#pragma once
// The onboard view: the image the drone's camera records, rendered on the CPU (no display, no
// GPU) from the world's occupied voxels (rasterised faces with a depth buffer, or sphere tracing
// of the distance field), with an analytic ground plane and the target drawn as a capsule.
#include <cinechaser/core/CameraModel.h>
#include <cinechaser/core/Options.h>
#include <cinechaser/report/VoxelMesh.h>
#include <cinechaser/simulation/RunRecord.h>
#include <cinechaser/world/Esdf.h>
#include <cinechaser/world/OccupancyGrid.h>
#include <mrpt/math/TPoint3D.h>

#include <opencv2/core.hpp>

#include <functional>
#include <optional>

namespace cinechaser {

/// Where the camera is and where its optical axis points.
struct CameraPose {
  mrpt::math::TPoint3D position{0, 0, 0};  ///< [m] optical centre
  double yaw = 0;                          ///< [rad] heading, counter-clockwise from +x
  double pitch_down = 0;                   ///< [rad] downward pitch of the optical axis
};

/// The camera pose of a run sample: the drone's position and yaw, and the camera's pitch as
/// recorded (the mount's, or the gimbal's at that instant).
CameraPose cameraPoseAt(const RunSample& sample);

/// Framing guide drawn over the onboard view.
enum class FramingGuide { kOff, kCentre, kThirds };

/// How the onboard view is rendered.
enum class OnboardRenderer {
  kRaster,      ///< raster: the voxel mesh's quads with a depth buffer (OnboardWorld::mesh)
  kSphereTrace  ///< sphere_trace: each pixel's ray traced through the field (OnboardWorld::field)
};

/// The colours a frame's image is given in.
enum class FrameColours {
  kBgr,         ///< CV_8UC3, BGR
  kYCbCrPlanes  ///< CV_8UC1 of 3 x height rows: the planes Y, Cb, Cr (JPEG's full-range YCbCr,
                ///< each at full resolution) one under the other, as a JPEG encoder takes them
};

/// Options of the onboard view (renderer, image size, the target's body, overlays).
struct OnboardViewOptions {
  OnboardRenderer renderer = OnboardRenderer::kRaster;  ///< how the image is made
  int width = 320;                                      ///< [px]
  int height = 240;                                     ///< [px]
  double target_radius = 0.3;  ///< [m] radius of the target's capsule (target -> aim point)
  double max_range = 80;       ///< [m] rays end here (sky beyond)
  double fog_distance = 45;    ///< [m] depth over which surfaces fade towards the horizon
  bool overlays = true;        ///< target box, occlusion marker, time
  FramingGuide guide = FramingGuide::kThirds;  ///< drawn when `overlays`
  int threads = 0;  ///< [-] rendering threads (0: one per hardware core); the image is the same
  FrameColours colours = FrameColours::kBgr;  ///< of the image (the shading is computed in them)
  bool depth_and_kind = true;  ///< fill the frame's depth and kind (else they are left empty)
};

/// What one pixel shows.
enum class PixelKind : std::uint8_t { kSky = 0, kGround = 1, kObstacle = 2, kTarget = 3 };

/// The world the onboard view is rendered from: the same voxels as a mesh (for the raster
/// renderer) or as their distance field (for the sphere tracer); only the one used must be set.
struct OnboardWorld {
  const Esdf* field = nullptr;  ///< surfaces are phi = 0 (best without the floor: the visibility
                                ///< field; rays then skim the ground plane in long steps)
  double ground_z = 0;          ///< [m] height of the ground plane, drawn beyond the map too
  const VoxelMesh* mesh = nullptr;  ///< exposed faces of the field's grid (meshOccupiedVoxels)
};

/// A rendered frame. `depth` and `kind` are what the image shows before the overlays (empty
/// unless OnboardViewOptions::depth_and_kind).
struct OnboardFrame {
  cv::Mat image;  ///< in OnboardViewOptions::colours (BGR by default), with the overlays
  cv::Mat depth;  ///< CV_32F [m] range along each pixel's ray to what it shows (+inf: sky)
  cv::Mat kind;   ///< CV_8U PixelKind per pixel
  std::optional<cv::Point2d> aim_pixel;  ///< projection of the aim point (when in front)
};

/// JPEG's full-range YCbCr (Y, Cb, Cr in [0, 255]) of a BGR colour, unrounded.
cv::Vec3d toYCbCr(const cv::Vec3d& bgr);

/// A BGR image (CV_8UC3) as FrameColours::kYCbCrPlanes, and back.
cv::Mat bgrToPlanes(const cv::Mat& bgr);
cv::Mat planesToBgr(const cv::Mat& planes);

/// Calls draw(target, colour) to draw a shape of the BGR colour `bgr` on an image in `colours`:
/// once on a BGR image, or once on each of the three planes with that plane's level of `bgr`
/// (the same pixels, blended the same way: the conversion is affine).
void drawInColours(cv::Mat& image, FrameColours colours, const cv::Scalar& bgr,
                   const std::function<void(cv::Mat&, const cv::Scalar&)>& draw);

/// The ground height of a grid: the top of the bottom layers that are at least
/// `floor_fraction` occupied, else the grid's lower face.
double groundHeight(const OccupancyGrid& grid, double floor_fraction = 0.9);

/// Unit direction of the ray through the centre of pixel (u, v) (u right, v down). The image is a
/// pinhole projection whose horizontal and vertical extents are the camera's hfov and vfov.
mrpt::math::TPoint3D pixelRay(const CameraPose& pose, const CameraOptions& camera, int width,
                              int height, double u, double v);

/// Pixel coordinates (u, v) of `point` (pixel centres at integers; may lie outside the image);
/// nothing when the point is not in front of the camera.
std::optional<cv::Point2d> projectToPixel(const CameraPose& pose, const CameraOptions& camera,
                                          int width, int height, const mrpt::math::TPoint3D& point);

/// Renders the view of a camera at `pose` for the run sample `sample` (its target, aim point,
/// line of sight and time). Surfaces are shaded by their normal (the face's, or the field's
/// gradient) under a fixed sun and faded with depth; the ground is a checkerboard of 1 m squares.
/// Throws std::invalid_argument for a missing mesh (raster), an empty field (sphere_trace) or a
/// bad image size.
OnboardFrame renderOnboardView(const OnboardWorld& world, const RunSample& sample,
                               const CameraPose& pose, const CameraOptions& camera,
                               const OnboardViewOptions& options);

}  // namespace cinechaser
