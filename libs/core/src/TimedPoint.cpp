#include <cinechaser/core/TimedPoint.h>

#include <cmath>

namespace cinechaser {

bool isFinite(const mrpt::math::TPoint3D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

}  // namespace cinechaser
