#pragma once
// The verdict of a run: did it do what a chase run is for, and if not, why.
#include <cinechaser/simulation/RunRecord.h>

#include <string>
#include <vector>

namespace cinechaser {

/// ok: the chase worked; degraded: it worked with notable trouble; failed: it did not work.
enum class VerdictLevel { kOk, kDegraded, kFailed };

/// Name of a level in lower snake case: "ok", "degraded", "failed".
const char* toString(VerdictLevel level);

/// The rules of computeVerdict, each with its threshold.
struct VerdictRules {
  double max_failed_replan_share = 0.5;  ///< [-] failed above this share of the replans
  double min_left_start_m = 0.5;         ///< [m] failed if the drone never got this far from its
                                         ///< start while the target moved min_target_travel_m
  double min_target_travel_m = 1.0;      ///< [m] target path length that calls for a move
  double degraded_failed_replan_share = 0.2;  ///< [-] degraded above this share of the replans
  double degraded_out_of_view_share = 0.25;   ///< [-] degraded when the target is out of view
                                              ///< (line of sight blocked or outside the FOV)
                                              ///< for more than this share of the run
};

/// A verdict and its reasons, one sentence each (empty for ok).
struct RunVerdict {
  VerdictLevel level = VerdictLevel::kOk;
  std::vector<std::string> reasons;
  bool failed() const { return level == VerdictLevel::kFailed; }
  /// "ok", or "failed: reason; reason".
  std::string summary() const;
};

/// The verdict of a run. failed: no samples; no replan ran; more than half of the replans
/// failed; the drone never left its start (hover) while the target moved; the target was never
/// in view; a collision. degraded: more than a fifth of the replans failed, the target was out
/// of view more than a quarter of the time, or a warning was found before the run.
RunVerdict computeVerdict(const RunRecord& run, const RunMetrics& metrics,
                          const VerdictRules& rules = {});

/// Exit status of an app after `runs` runs: 2 when any run collided (`collided` of them), else
/// 3 when any run's verdict is failed (`failed` names them), else 0; with the line to print on
/// stderr (empty for 0).
struct RunsExitStatus {
  int status = 0;
  std::string message;
};
RunsExitStatus runsExitStatus(std::size_t runs, int collided,
                              const std::vector<std::string>& failed);

}  // namespace cinechaser
