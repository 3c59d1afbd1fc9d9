#include <cinechaser/pipeline/ReplanStatus.h>

namespace cinechaser {

const char* toString(ReplanStatus status) {
  switch (status) {
    case ReplanStatus::kNotDue:
      return "not_due";
    case ReplanStatus::kOk:
      return "ok";
    case ReplanStatus::kNoForecast:
      return "no_forecast";
    case ReplanStatus::kPreplanFailed:
      return "preplan_failed";
    case ReplanStatus::kSmootherFailed:
      return "smoother_failed";
    case ReplanStatus::kOverTimeBudget:
      return "over_time_budget";
    case ReplanStatus::kInjectedFault:
      return "injected_fault";
    case ReplanStatus::kPlanUnsafe:
      return "plan_unsafe";
    case ReplanStatus::kPlanLostClearance:
      return "plan_lost_clearance";
  }
  return "unknown";
}

const char* toString(ReplanFallback fallback) {
  switch (fallback) {
    case ReplanFallback::kNone:
      return "none";
    case ReplanFallback::kKeepLastPlan:
      return "keep_last_plan";
    case ReplanFallback::kBrake:
      return "brake";
    case ReplanFallback::kHover:
      return "hover";
    case ReplanFallback::kEscape:
      return "escape";
  }
  return "unknown";
}

}  // namespace cinechaser
