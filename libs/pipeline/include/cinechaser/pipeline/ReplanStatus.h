#pragma once
// What one step of the receding-horizon loop ended with, and the fallback it engaged.

namespace cinechaser {

/// Outcome of one ChasePipeline::step(); StepReport::message explains it in words.
enum class ReplanStatus {
  kNotDue,             ///< no replan this step (none due, or no forecast yet); the plan stays clear
  kOk,                 ///< a replan succeeded in every stage and its plan was adopted
  kNoForecast,         ///< the prediction gave no forecast (the previous one, if any, is kept)
  kPreplanFailed,      ///< the preplanner gave no usable viewpoints (PreplanResult::usable())
  kSmootherFailed,     ///< the smoother gave no usable trajectory (SmootherResult::usable())
  kOverTimeBudget,     ///< the replan took longer than time_budget: its plan is discarded
  kInjectedFault,      ///< fault injection: the plan is discarded as if over its time budget
  kPlanUnsafe,         ///< the smoothed plan keeps less than plan_min_clearance: discarded
  kPlanLostClearance,  ///< between replans, the current plan lost its clearance
};

/// Name of a status in lower snake case, e.g. "ok", "preplan_failed".
const char* toString(ReplanStatus status);

/// What the loop does instead of a new plan.
/// kEscape: the chaser was at rest closer than r_safe to an obstacle (no graph edge may leave
/// it), or at rest with no graph path; it follows the shortest path, bent round corners where no
/// straight one exists, that keeps its clearance, to phi >= r_safe + escape margin (and, with no
/// graph path, to a point that sees the target from [d_l, d_u]).
enum class ReplanFallback { kNone, kKeepLastPlan, kBrake, kHover, kEscape };

/// Name of a fallback in lower snake case, e.g. "keep_last_plan".
const char* toString(ReplanFallback fallback);

}  // namespace cinechaser
