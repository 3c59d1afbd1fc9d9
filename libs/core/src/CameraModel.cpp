#include <cinechaser/core/CameraModel.h>
#include <mrpt/core/bits_math.h>

#include <algorithm>
#include <cmath>

namespace cinechaser {
namespace {

using Framing = CameraOptions::Framing;
const ChoiceNames<Framing> kFramingNames = {{Framing::kCentre, "centre"},
                                            {Framing::kThirds, "thirds"}};

/// Camera axes in the world frame for yaw and pitch (down): forward f, left l, up u.
struct Axes {
  mrpt::math::TPoint3D f, l, u;
};
Axes cameraAxes(double yaw, double pitch) {
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  return {{cp * cy, cp * sy, -sp}, {-sy, cy, 0}, {sp * cy, sp * sy, cp}};
}

double dot(const mrpt::math::TPoint3D& a, const mrpt::math::TPoint3D& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}

}  // namespace

const char* toString(CameraOptions::Framing framing) { return choiceName(framing, kFramingNames); }

void CameraOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                       const std::string& s) {
  MRPT_LOAD_CONFIG_VAR_DEGREES(pitch_down, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(hfov, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(vfov, c, s);
  loadChoice(c, s, "framing", framing, kFramingNames);
  MRPT_LOAD_CONFIG_VAR_DEGREES(margin, c, s);
  MRPT_LOAD_CONFIG_VAR(gimbal, bool, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(gimbal_pitch_min, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(gimbal_pitch_max, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(gimbal_rate, c, s);
}

void CameraOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT(
      "pitch_down", pitch_down, "[deg] downward pitch of the camera axis (gimbal: at the start)");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("hfov", hfov, "[deg] full horizontal field of view");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("vfov", vfov, "[deg] full vertical field of view");
  saveChoice(c, s, "framing", framing, kFramingNames,
             "desired image point of the aim point: " + choiceList(kFramingNames));
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("margin", margin,
                                       "[deg] plans keep the aim point this far inside the image");
  MRPT_SAVE_CONFIG_VAR_COMMENT(gimbal, "the camera pitch is actuated by a gimbal");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("gimbal_pitch_min", gimbal_pitch_min,
                                       "[deg] least gimbal pitch down");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("gimbal_pitch_max", gimbal_pitch_max,
                                       "[deg] largest gimbal pitch down");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("gimbal_rate", gimbal_rate,
                                       "[deg/s] gimbal pitch rate limit");
}

void CameraOptions::validate(const std::string& s) const {
  requireOption(std::abs(pitch_down) < M_PI / 2, s, "pitch_down", mrpt::RAD2DEG(pitch_down),
                "must be within (-90, 90) degrees");
  requireOption(hfov > 0 && hfov < M_PI, s, "hfov", mrpt::RAD2DEG(hfov),
                "must be within (0, 180) degrees");
  requireOption(vfov > 0 && vfov < M_PI, s, "vfov", mrpt::RAD2DEG(vfov),
                "must be within (0, 180) degrees");
  // The desired image point must lie inside the image shrunk by the margin.
  requireOption(std::isfinite(margin) && margin >= 0 &&
                    margin + std::max(desiredLeft(), desiredDown()) < 0.5 * std::min(hfov, vfov),
                s, "margin", mrpt::RAD2DEG(margin),
                "must be >= 0 and leave the desired image point inside the shrunk image");
  if (!gimbal) return;
  requireOption(std::abs(gimbal_pitch_min) < M_PI / 2, s, "gimbal_pitch_min",
                mrpt::RAD2DEG(gimbal_pitch_min), "must be within (-90, 90) degrees");
  requireOption(std::abs(gimbal_pitch_max) < M_PI / 2 && gimbal_pitch_max >= gimbal_pitch_min, s,
                "gimbal_pitch_max", mrpt::RAD2DEG(gimbal_pitch_max),
                "must be within [gimbal_pitch_min, 90) degrees");
  requireOption(pitch_down >= gimbal_pitch_min && pitch_down <= gimbal_pitch_max, s, "pitch_down",
                mrpt::RAD2DEG(pitch_down), "must be within [gimbal_pitch_min, gimbal_pitch_max]");
  requireOption(std::isfinite(gimbal_rate) && gimbal_rate > 0, s, "gimbal_rate",
                mrpt::RAD2DEG(gimbal_rate), "must be finite and > 0");
}

double CameraOptions::desiredLeft() const {
  return framing == Framing::kThirds ? std::atan(std::tan(0.5 * hfov) / 3) : 0.0;
}

double CameraOptions::desiredDown() const {
  return framing == Framing::kThirds ? std::atan(std::tan(0.5 * vfov) / 3) : 0.0;
}

std::pair<double, double> CameraOptions::depressionWindow() const {
  const double half = 0.5 * vfov - margin;
  const double lo = gimbal ? gimbal_pitch_min : pitch_down;
  const double hi = gimbal ? gimbal_pitch_max : pitch_down;
  return {std::max(-M_PI / 2, lo - half), std::min(M_PI / 2, hi + half)};
}

bool inFieldOfView(const CameraOptions& cam, const mrpt::math::TPoint3D& camera, double yaw,
                   double pitch, const mrpt::math::TPoint3D& point, double margin) {
  const mrpt::math::TPoint3D d = point - camera;
  const Axes ax = cameraAxes(yaw, pitch);
  const double df = dot(d, ax.f);
  if (!(df > 0)) return false;
  const double dl = dot(d, ax.l), du = dot(d, ax.u);
  return std::abs(std::atan2(dl, df)) <= 0.5 * cam.hfov - margin &&
         std::abs(std::atan2(du, df)) <= 0.5 * cam.vfov - margin;
}

double framingError(const CameraOptions& cam, const mrpt::math::TPoint3D& camera, double yaw,
                    double pitch, const mrpt::math::TPoint3D& point) {
  const mrpt::math::TPoint3D d = point - camera;
  const Axes ax = cameraAxes(yaw, pitch);
  // Desired ray in the pinhole image plane at unit depth: left by tan(left), down by tan(down).
  const double tl = std::tan(cam.desiredLeft()), td = std::tan(cam.desiredDown());
  return angleBetween(d, ax.f + ax.l * tl - ax.u * td);
}

mrpt::math::TPoint3D opticalAxis(double yaw, double pitch) { return cameraAxes(yaw, pitch).f; }

double angleBetween(const mrpt::math::TPoint3D& a, const mrpt::math::TPoint3D& b) {
  const double n = a.norm() * b.norm();
  if (!(n > 0)) return M_PI;
  // atan2 of |a x b| and a.b is accurate at small angles too.
  const mrpt::math::TPoint3D c{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
  return std::atan2(c.norm(), dot(a, b));
}

double depression(const mrpt::math::TPoint3D& camera, const mrpt::math::TPoint3D& point) {
  const mrpt::math::TPoint3D d = point - camera;
  return std::atan2(-d.z, std::hypot(d.x, d.y));
}

}  // namespace cinechaser
