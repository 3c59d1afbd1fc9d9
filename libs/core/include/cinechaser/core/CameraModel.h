#pragma once
#include <cinechaser/core/Options.h>
#include <mrpt/math/TPoint3D.h>

#include <cmath>
#include <utility>

namespace cinechaser {

/// The camera on the drone, INI section [camera]: a pinhole looking along the drone's yaw,
/// pitched down by its mount, or on a pitch gimbal. Read by the preplanner (framing window),
/// the smoother (yaw and gimbal pitch), the pipeline (recovery) and the simulator (metrics).
struct CameraOptions : public StageOptions {
  /// Where the aim point is held in the image (INI: centre | thirds). thirds: on the lower
  /// third line, on the left third line (the rule-of-thirds point below left of the centre).
  enum class Framing { kCentre, kThirds };

  double pitch_down = 13.0 * M_PI / 180;  ///< [rad] downward pitch of the optical axis (INI:
                                          ///< degrees); with a gimbal, its pitch at the start
  double hfov = 90.0 * M_PI / 180;        ///< [rad] full horizontal field of view (INI: degrees)
  double vfov = 60.0 * M_PI / 180;        ///< [rad] full vertical field of view (INI: degrees)
  Framing framing = Framing::kCentre;     ///< desired image point of the aim point
  double margin = 5.0 * M_PI / 180;       ///< [rad] (INI: deg) plans keep the aim point this far
                                          ///< inside every image edge
  bool gimbal = false;                    ///< the pitch is actuated (else fixed at pitch_down)
  double gimbal_pitch_min = -20.0 * M_PI / 180;  ///< [rad] (INI: deg) least gimbal pitch down
  double gimbal_pitch_max = 80.0 * M_PI / 180;   ///< [rad] (INI: deg) largest gimbal pitch down
  double gimbal_rate = 60.0 * M_PI / 180;        ///< [rad/s] (INI: deg/s) gimbal pitch rate limit

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& c, const std::string& s) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& c, const std::string& s) const override;
  void validate(const std::string& section) const override;

  /// [rad] angle of the desired image point left of the optical axis (pinhole, 0 at centre).
  double desiredLeft() const;
  /// [rad] angle of the desired image point below the optical axis (pinhole, 0 at centre).
  double desiredDown() const;
  /// [rad] line-of-sight depressions (angle of the aim point below the horizontal, seen from
  /// the camera) that keep the aim point `margin` inside the image's upper and lower edges,
  /// for some pitch the camera can take (the mount pitch, or the gimbal's range).
  std::pair<double, double> depressionWindow() const;
  /// [rad] the pitch the camera has when its planned pitch is `planned` (fixed: pitch_down).
  double pitchOf(double planned) const { return gimbal ? planned : pitch_down; }
};

/// INI spelling of a framing: "centre" or "thirds".
const char* toString(CameraOptions::Framing framing);

/// True when `point` is inside the field of view of a camera at `camera` with yaw `yaw` [rad]
/// and pitch `pitch` [rad] (down), shrunk by `margin` [rad] on every edge.
bool inFieldOfView(const CameraOptions& cam, const mrpt::math::TPoint3D& camera, double yaw,
                   double pitch, const mrpt::math::TPoint3D& point, double margin = 0.0);

/// [rad] angle between the ray from `camera` to `point` and the desired image ray of a
/// camera with yaw `yaw` and pitch `pitch` (the framing error; pi when `point` is `camera`).
double framingError(const CameraOptions& cam, const mrpt::math::TPoint3D& camera, double yaw,
                    double pitch, const mrpt::math::TPoint3D& point);

/// Unit optical axis of a camera with yaw `yaw` and pitch `pitch` (down) [rad].
mrpt::math::TPoint3D opticalAxis(double yaw, double pitch);

/// [rad] angle between two non-zero vectors (pi when one is zero).
double angleBetween(const mrpt::math::TPoint3D& a, const mrpt::math::TPoint3D& b);

/// [rad] depression of `point` seen from `camera`: the angle of the ray below the horizontal.
double depression(const mrpt::math::TPoint3D& camera, const mrpt::math::TPoint3D& point);

}  // namespace cinechaser
