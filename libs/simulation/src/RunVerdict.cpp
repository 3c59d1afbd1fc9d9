#include <cinechaser/io/TextFormat.h>
#include <cinechaser/simulation/RunVerdict.h>

#include <algorithm>

namespace cinechaser {
namespace {

std::string fixed(double v, int digits) { return textformat::formatFixed(v, digits); }

}  // namespace

const char* toString(VerdictLevel level) {
  switch (level) {
    case VerdictLevel::kOk:
      return "ok";
    case VerdictLevel::kDegraded:
      return "degraded";
    case VerdictLevel::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string RunVerdict::summary() const {
  std::string s = toString(level);
  for (std::size_t i = 0; i < reasons.size(); ++i) s += (i == 0 ? ": " : "; ") + reasons[i];
  return s;
}

RunVerdict computeVerdict(const RunRecord& run, const RunMetrics& m, const VerdictRules& rules) {
  std::vector<std::string> failed, degraded;
  if (run.samples.empty()) {
    failed.push_back("the run produced no samples");
  } else {
    const auto& start = run.samples.front().chaser;
    double farthest = 0, in_view_s = 0, target_travel = 0;
    for (std::size_t i = 0; i < run.samples.size(); ++i) {
      const RunSample& s = run.samples[i];
      farthest = std::max(farthest, (s.chaser - start).norm());
      if (i > 0) target_travel += (s.target - run.samples[i - 1].target).norm();
      const double dt = i + 1 < run.samples.size() ? run.samples[i + 1].t - s.t
                        : i > 0                    ? s.t - run.samples[i - 1].t
                                                   : 0;
      if (s.line_of_sight_free && s.in_fov) in_view_s += dt;
    }
    const bool ever_in_view =
        std::any_of(run.samples.begin(), run.samples.end(),
                    [](const RunSample& s) { return s.line_of_sight_free && s.in_fov; });
    if (target_travel >= rules.min_target_travel_m && farthest < rules.min_left_start_m)
      failed.push_back("the drone never left its start (at most " + fixed(farthest, 2) +
                       " m from it while the target moved " + fixed(target_travel, 1) + " m)");
    if (!ever_in_view)
      failed.push_back(
          "the target was never in view (line of sight blocked or outside the field of view in "
          "every sample)");
    else if (m.sim_duration_s > 0 &&
             1 - in_view_s / m.sim_duration_s > rules.degraded_out_of_view_share)
      degraded.push_back("the target was out of view " +
                         fixed(100 * (1 - in_view_s / m.sim_duration_s), 0) + " % of the time");
  }
  if (m.replans == 0) {
    failed.push_back("no replan ran");
  } else {
    const double share = static_cast<double>(m.replan_failures) / m.replans;
    const std::string what =
        std::to_string(m.replan_failures) + " of " + std::to_string(m.replans) + " replans failed";
    if (share > rules.max_failed_replan_share)
      failed.push_back(what + " (more than " + fixed(100 * rules.max_failed_replan_share, 0) +
                       " %)");
    else if (share > rules.degraded_failed_replan_share)
      degraded.push_back(what);
  }
  if (m.collisions > 0) failed.push_back(std::to_string(m.collisions) + " collision(s)");
  for (const auto& w : run.warnings) degraded.push_back("warning before the run: " + w);

  RunVerdict v;
  if (!failed.empty()) {
    v.level = VerdictLevel::kFailed;
    v.reasons = std::move(failed);
    v.reasons.insert(v.reasons.end(), degraded.begin(), degraded.end());
  } else if (!degraded.empty()) {
    v.level = VerdictLevel::kDegraded;
    v.reasons = std::move(degraded);
  }
  return v;
}

RunsExitStatus runsExitStatus(std::size_t runs, int collided,
                              const std::vector<std::string>& failed) {
  RunsExitStatus e;
  if (failed.empty() && collided == 0) return e;
  e.status = collided > 0 ? 2 : 3;
  if (collided > 0) e.message = std::to_string(collided) + " run(s) had collisions";
  if (!failed.empty()) {
    if (!e.message.empty()) e.message += "; ";
    e.message += std::to_string(failed.size()) + " of " + std::to_string(runs) +
                 " run(s) failed (verdict failed):";
    for (const auto& n : failed) e.message += " " + n;
  }
  return e;
}

}  // namespace cinechaser
