#pragma once
#include <cinechaser/world/Esdf.h>
#include <mrpt/math/TPoint3D.h>

#include <optional>
#include <vector>

namespace cinechaser {

/// Data of one preplan (paper §IV): the chaser at t_0 and the predicted aim points at t_1..t_N.
struct PreplanInput {
  mrpt::math::TPoint3D chaser{0, 0, 0};  ///< [m] v_0 = x_c(t_0)
  std::vector<mrpt::math::TPoint3D>
      targets;  ///< [m] aim points x^_{p,k}, k = 1..N (one layer each)
  /// [m] aim point x^_{p,0} at t_0, used by c_v of the first edge; absent: targets[0] is used.
  std::optional<mrpt::math::TPoint3D> target_start;
  const Esdf* collision = nullptr;   ///< phi for clearance (floor included)
  const Esdf* visibility = nullptr;  ///< phi for psi (floor removed); nullptr: use `collision`
};

}  // namespace cinechaser
