#pragma once
// Replaying a recorded sequence through the chase navigator.
#include <cinechaser/simulation/ChaseHarness.h>
#include <cinechaser/simulation/PlaybackScenario.h>
#include <cinechaser/simulation/RunRecord.h>

namespace cinechaser {

/// Replays `ps` as it would run live: the drone is driven by a ChaseNavigator whose clock is
/// the rawlog's; each target observation is handed over at its own stamp and a navigation step
/// runs right then, and further steps run every [playback] dt until the last observation plus
/// `tail`. The drone follows its commanded reference exactly. Samples (every dt from the first
/// observation) hold the observed target path (observations joined linearly), psi on the
/// visibility field, phi on the collision field and the camera's FOV check.
RunRecord replay(const PlaybackScenario& ps, const ProgressCallback& progress = {});

}  // namespace cinechaser
