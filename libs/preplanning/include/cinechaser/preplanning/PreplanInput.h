#pragma once
#include <cinechaser/core/CameraModel.h>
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
  /// [m] observed aim point some time before t_0 (cost = footage, w_travel > 0: its step to
  /// target_start counts in the travel term's turn gate, so that a turn the target has just made
  /// is seen); absent: the forecast alone.
  std::optional<mrpt::math::TPoint3D> target_past;
  const Esdf* collision = nullptr;   ///< phi for clearance (floor included)
  const Esdf* visibility = nullptr;  ///< phi for psi (floor removed); nullptr: use `collision`
  /// Camera whose image must hold the aim point (cost = footage: framing window of candidates
  /// and edges); nullptr: no framing window.
  const CameraOptions* camera = nullptr;
  /// [m] the previous plan's chaser position at t_1..t_N (cost = footage: consistency term);
  /// empty, or nullopt at a k: no previous plan there.
  std::vector<std::optional<mrpt::math::TPoint3D>> previous;
  /// The observed aim point is at the image edge or out of the image now (cost = footage): the
  /// consistency term is dropped and the framing term (weight w_recovery) pulls the viewpoints
  /// to the desired image ray.
  bool recovering = false;
};

}  // namespace cinechaser
