#pragma once
// Helpers shared by the io tests: a private temporary folder and a synthetic run record.
#include <cinechaser/core/Time.h>
#include <cinechaser/pipeline/RunRecord.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace cinechaser::testing {

/// A fresh folder under the system temp dir, removed with its contents at destruction.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "cinechaser_io_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }
  /// Names of the entries in the folder, sorted.
  std::vector<std::string> list() const {
    std::vector<std::string> n;
    for (const auto& e : std::filesystem::directory_iterator(path_)) n.push_back(e.path().filename().string());
    std::sort(n.begin(), n.end());
    return n;
  }

 private:
  std::filesystem::path path_;
};

inline void writeText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

inline std::string readText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// A run of `n` samples at 10 Hz: the target moves along +x at 0.5 m/s, the chaser 2 m behind
/// (-x) and 1.5 m up; samples 10..14 are occluded, 20..22 out of the FOV; one replan per 5
/// samples with 6 planned points, 4 viewpoints and 5 predicted points; one observation per
/// 2 samples.
inline RunRecord syntheticRun(int n = 50) {
  RunRecord run;
  run.name = "synthetic";
  run.start = timestampFromSeconds(1.7e9);
  run.via_points = {{2, 0, 0}, {4, 1, 0}};
  for (int i = 0; i < n; ++i) {
    RunSample s;
    s.t = 0.1 * i;
    s.target = {0.5 * s.t, 0, 0};
    s.aim = {s.target.x, 0, 0.5};
    s.chaser = {s.target.x - 2, 0.2, 1.5};
    s.yaw = 0.01 * i;
    s.line_of_sight_free = !(i >= 10 && i < 15);
    s.psi = s.line_of_sight_free ? 0.8 : 0;
    s.phi_chaser = 1.0 + 0.01 * i;
    s.phi_target = 0.5;
    s.in_fov = !(i >= 20 && i < 23);
    s.observed = i % 2 == 0;
    run.samples.push_back(s);
    if (i % 2 == 0) run.observations.push_back({addSeconds(run.start, s.t), s.target});
    if (i % 5 == 0) {
      ReplanRecord r;
      r.t = s.t;
      r.ok = i != 25;
      r.fallback = i == 25 ? ReplanFallback::kKeepLastPlan : ReplanFallback::kNone;
      r.status = r.ok ? ReplanStatus::kOk : ReplanStatus::kInjectedFault;
      r.message = r.ok ? "" : "injected fault, \"stale\"; fallback: keep_last_plan";
      r.new_prediction = i % 10 == 0;
      r.prediction_ms = 0.4;
      r.preplanning_ms = 2 + 0.1 * i;
      r.smoothing_ms = 1;
      r.total_ms = r.prediction_ms + r.preplanning_ms + r.smoothing_ms;
      for (int k = 0; k < 6; ++k) r.planned.push_back({s.chaser.x + 0.2 * k, 0.2, 1.5});
      for (int k = 0; k < 4; ++k) r.viewpoints.push_back({s.chaser.x + 0.5 * k, 0.2, 1.5});
      for (int k = 0; k < 5; ++k) r.predicted_target.push_back({s.target.x + 0.3 * k, 0, 0.5});
      run.replans.push_back(r);
    }
  }
  return run;
}

}  // namespace cinechaser::testing
