#pragma once
#include <cinechaser/core/Options.h>
#include <mrpt/math/TPoint3D.h>

namespace cinechaser {

/// A camera fixed to the drone, looking along its yaw and pitched down.
struct CameraOptions : public StageOptions {
  double pitch_down =
      13.0 * M_PI / 180;            ///< [rad] downward pitch of the optical axis (INI: degrees)
  double hfov = 90.0 * M_PI / 180;  ///< [rad] full horizontal field of view (INI: degrees)
  double vfov = 60.0 * M_PI / 180;  ///< [rad] full vertical field of view (INI: degrees)

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;
};

/// True when `point` is inside the field of view of a camera at `camera` with yaw `yaw` [rad].
bool inFieldOfView(const CameraOptions& cam, const mrpt::math::TPoint3D& camera, double yaw,
                   const mrpt::math::TPoint3D& point);

}  // namespace cinechaser
