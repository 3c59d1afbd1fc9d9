#include <cinechaser/simulation/CameraModel.h>

#include <cmath>

namespace cinechaser {

void CameraOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                       const std::string& s) {
  MRPT_LOAD_CONFIG_VAR_DEGREES(pitch_down, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(hfov, c, s);
  MRPT_LOAD_CONFIG_VAR_DEGREES(vfov, c, s);
}

void CameraOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("pitch_down", pitch_down,
                                       "[deg] downward pitch of the camera axis");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("hfov", hfov, "[deg] full horizontal field of view");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("vfov", vfov, "[deg] full vertical field of view");
}

void CameraOptions::validate(const std::string& s) const {
  requireOption(std::abs(pitch_down) < M_PI / 2, s, "pitch_down", pitch_down * 180 / M_PI,
                "must be within (-90, 90) degrees");
  requireOption(hfov > 0 && hfov < M_PI, s, "hfov", hfov * 180 / M_PI,
                "must be within (0, 180) degrees");
  requireOption(vfov > 0 && vfov < M_PI, s, "vfov", vfov * 180 / M_PI,
                "must be within (0, 180) degrees");
}

bool inFieldOfView(const CameraOptions& cam, const mrpt::math::TPoint3D& camera, double yaw,
                   const mrpt::math::TPoint3D& point) {
  const mrpt::math::TPoint3D d = point - camera;
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(cam.pitch_down),
               sp = std::sin(cam.pitch_down);
  // Camera axes in the world frame: forward f, left l, up u.
  const mrpt::math::TPoint3D f{cp * cy, cp * sy, -sp}, l{-sy, cy, 0}, u{sp * cy, sp * sy, cp};
  const double df = d.x * f.x + d.y * f.y + d.z * f.z;
  if (!(df > 0)) return false;
  const double dl = d.x * l.x + d.y * l.y + d.z * l.z, du = d.x * u.x + d.y * u.y + d.z * u.z;
  return std::abs(std::atan2(dl, df)) <= 0.5 * cam.hfov &&
         std::abs(std::atan2(du, df)) <= 0.5 * cam.vfov;
}

}  // namespace cinechaser
