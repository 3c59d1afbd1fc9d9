#pragma once
// What the onboard view's two renderers share: the camera's axes, the target's capsule, and the
// palette and shading of sky, ground, obstacles and target.
#include <cinechaser/core/CameraModel.h>
#include <cinechaser/report/OnboardView.h>
#include <mrpt/math/TPoint3D.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

namespace cinechaser {
namespace onboard {

using mrpt::math::TPoint3D;

constexpr double kInf = std::numeric_limits<double>::infinity();

const cv::Vec3d kSkyHorizon(235, 218, 196), kSkyZenith(205, 150, 90);  // BGR
const cv::Vec3d kGroundLight(150, 172, 150), kGroundDark(122, 146, 124);
const cv::Vec3d kObstacleLow(150, 156, 166), kObstacleHigh(214, 222, 230);
const cv::Vec3d kTargetColour(40, 40, 215);

inline double dot(const TPoint3D& a, const TPoint3D& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

/// Camera axes in the world frame: forward, right, up (right = -left of inFieldOfView), and the
/// tangents of the half fields of view.
struct CameraAxes {
  TPoint3D f, r, u;
  double tan_h, tan_v;
};

inline CameraAxes cameraAxes(const CameraPose& pose, const CameraOptions& cam) {
  const double cy = std::cos(pose.yaw), sy = std::sin(pose.yaw), cp = std::cos(pose.pitch_down),
               sp = std::sin(pose.pitch_down);
  return {{cp * cy, cp * sy, -sp},
          {sy, -cy, 0},
          {sp * cy, sp * sy, cp},
          std::tan(0.5 * cam.hfov),
          std::tan(0.5 * cam.vfov)};
}

/// Image-plane coordinates (at unit forward distance) of the centre of column u and of row v.
inline double columnX(const CameraAxes& a, int width, double u) {
  return (2 * (u + 0.5) / width - 1) * a.tan_h;
}
inline double rowY(const CameraAxes& a, int height, double v) {
  return (1 - 2 * (v + 0.5) / height) * a.tan_v;
}

/// Unit ray through pixel (u, v).
inline TPoint3D rayThrough(const CameraAxes& a, int width, int height, double u, double v) {
  const TPoint3D d = a.f + a.r * columnX(a, width, u) + a.u * rowY(a, height, v);
  return d * (1.0 / d.norm());
}

/// First t >= 0 at which o + t d (d a unit vector) meets the capsule of radius r around segment
/// a-b (inf: none).
double rayCapsule(const TPoint3D& o, const TPoint3D& d, const TPoint3D& a, const TPoint3D& b,
                  double r);

/// Outward unit normal of the capsule around a-b at its surface point p.
TPoint3D capsuleNormal(const TPoint3D& p, const TPoint3D& a, const TPoint3D& b);

inline cv::Vec3d mix(const cv::Vec3d& a, const cv::Vec3d& b, double s) {
  return a * (1 - s) + b * s;
}

/// The sky seen along the unit direction d.
inline cv::Vec3d skyColour(const TPoint3D& d) {
  return mix(kSkyHorizon, kSkyZenith, std::clamp(d.z, 0.0, 1.0));
}

/// The light of a surface: kAmbient + kDiffuse x the cosine of its normal to the sun's direction.
constexpr double kAmbient = 0.42, kDiffuse = 0.58;

/// Unit vector towards the fixed sun.
const TPoint3D& sunDirection();

/// Lambert factor (with an ambient term) of a surface of unit normal n under the fixed sun.
inline double sunLight(const TPoint3D& normal) {
  return kAmbient + kDiffuse * std::max(0.0, dot(normal, sunDirection()));
}

/// Lit colour of `base` faded towards the horizon's colour by `fog` in [0, 1].
inline cv::Vec3d fogged(const cv::Vec3d& base, double light, double fog) {
  return mix(base * light, kSkyHorizon, fog);
}

/// Lambert under the sun, then fog towards the horizon with depth (1 - exp(-range / fog_distance)).
inline cv::Vec3d shade(const cv::Vec3d& base, const TPoint3D& normal, double range,
                       double fog_distance) {
  return fogged(base, sunLight(normal), 1 - std::exp(-range / fog_distance));
}

/// Whether the ground's 1 m square holding (x, y) is a dark one.
inline bool darkSquare(double x, double y) {
  return (static_cast<long>(std::floor(x)) + static_cast<long>(std::floor(y))) & 1;
}

/// Colour of obstacles at height z over the ground (lighter higher up, to the top of the map).
inline cv::Vec3d obstacleBase(double z, double ground_z, double top_z) {
  return mix(kObstacleLow, kObstacleHigh,
             std::clamp((z - ground_z) / std::max(1.0, top_z - ground_z), 0.0, 1.0));
}

inline cv::Vec3b toPixel(const cv::Vec3d& c) {
  return cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                   cv::saturate_cast<uchar>(c[2]));
}

/// Runs rows(begin, end) over [0, height) in `threads` bands (0: one per hardware core).
void forRowBands(int height, int threads, const std::function<void(int, int)>& rows);

}  // namespace onboard

/// The raster renderer: fills `frame`'s image, depth and kind (no overlays) from the quads of
/// `world.mesh`, the ground plane and the target's capsule.
void rasterOnboardView(const OnboardWorld& world, const RunSample& sample, const CameraPose& pose,
                       const CameraOptions& camera, const OnboardViewOptions& options,
                       OnboardFrame& frame);

}  // namespace cinechaser
