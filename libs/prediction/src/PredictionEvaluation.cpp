#include <cinechaser/core/PiecewiseLinearTrajectory.h>
#include <cinechaser/prediction/Prediction.h>
#include <cinechaser/prediction/PredictionEvaluation.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cinechaser {

using mrpt::math::TPoint3D;

void ViaPointPlacementOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                                  const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(spacing, double, c, s);
  MRPT_LOAD_CONFIG_VAR(turn, double, c, s);
}

void ViaPointPlacementOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                                const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(spacing, "[m] a via-point at least every this much path length");
  MRPT_SAVE_CONFIG_VAR_COMMENT(turn, "[deg] and wherever the heading turned this much");
}

void ViaPointPlacementOptions::validate(const std::string& s) const {
  requireOption(std::isfinite(spacing) && spacing >= 0.01, s, "spacing", spacing,
                "must be finite and >= 0.01 m");
  requireOption(turn > 0 && turn <= 180, s, "turn", turn, "must be in (0, 180] degrees");
}

std::vector<TPoint3D> placeViaPoints(const TimedPoints& path,
                                     const ViaPointPlacementOptions& options) {
  return placeViaPoints(path, options.spacing, options.turn);
}

void PredictionEvaluationOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& c,
                                                     const std::string& s) {
  MRPT_LOAD_CONFIG_VAR(prediction_period, double, c, s);
  MRPT_LOAD_CONFIG_VAR(min_history, double, c, s);
  MRPT_LOAD_CONFIG_VAR(error_step, double, c, s);
  MRPT_LOAD_CONFIG_VAR(bend_clearance, double, c, s);
}

void PredictionEvaluationOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                                   const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(prediction_period, "[s] time between two predictions");
  MRPT_SAVE_CONFIG_VAR_COMMENT(min_history, "[s] observed history before the first prediction");
  MRPT_SAVE_CONFIG_VAR_COMMENT(error_step, "[s] sampling of the displacement error");
  MRPT_SAVE_CONFIG_VAR_COMMENT(bend_clearance,
                               "[m] obstacle-bent: constant velocity gets below this phi");
}

void PredictionEvaluationOptions::validate(const std::string& s) const {
  // Both steps set how many predictions and error samples a sequence takes: bounded below.
  requireOption(std::isfinite(prediction_period) && prediction_period >= 0.01, s,
                "prediction_period", prediction_period, "must be finite and >= 0.01 s");
  requireOption(std::isfinite(min_history) && min_history >= 0, s, "min_history", min_history,
                "must be >= 0");
  requireOption(std::isfinite(error_step) && error_step >= 1e-3, s, "error_step", error_step,
                "must be finite and >= 0.001 s");
  requireOption(std::isfinite(bend_clearance), s, "bend_clearance", bend_clearance,
                "must be finite");
}

std::vector<TPoint3D> placeViaPoints(const TimedPoints& path, double spacing, double turn_deg) {
  std::vector<TPoint3D> via;
  if (path.size() < 2) return via;
  constexpr double kChord =
      0.5;  // [m] headings are taken over chords at least this long (odometry noise)
  const double turn = turn_deg * M_PI / 180.0;
  auto headingAt =
      [&](std::size_t i) {  // direction of travel into point i, NaN if it has not moved
        std::size_t j = i;
        while (j > 0 && (path[i].position - path[j].position).norm() < kChord) --j;
        const TPoint3D d = path[i].position - path[j].position;
        return std::hypot(d.x, d.y) < kChord ? std::nan("") : std::atan2(d.y, d.x);
      };
  double along = 0, ref_heading = std::nan("");
  for (std::size_t i = 1; i < path.size(); ++i) {
    const TPoint3D d = path[i].position - path[i - 1].position;
    along += std::hypot(d.x, d.y);
    const double heading = headingAt(i);
    if (!std::isfinite(ref_heading)) ref_heading = heading;
    const bool turned = std::isfinite(heading) && std::isfinite(ref_heading) &&
                        std::abs(std::remainder(heading - ref_heading, 2 * M_PI)) >= turn;
    if (along >= spacing || turned) {
      via.push_back(path[i].position);
      along = 0;
      ref_heading = heading;
    }
  }
  if (via.empty() || (via.back() - path.back().position).norm() > 1e-9)
    via.push_back(path.back().position);
  return via;
}

namespace {

constexpr double kTurn = 30.0 * M_PI / 180.0;  // [rad] a case "turns" beyond this heading change

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

PredictionEvaluation evaluatePredictions(const TimedPoints& path,
                                         const std::vector<TPoint3D>& via_points, const Esdf& esdf,
                                         const PredictionOptions& options,
                                         const PredictionEvaluationOptions& eval,
                                         const std::vector<double>& horizons) {
  eval.validate("prediction_eval");
  double h_max = 0;
  for (double h : horizons) {
    if (!(h > 0 && h <= options.horizon)) {
      std::ostringstream os;
      os << "evaluatePredictions: horizon " << h << " must be in (0, " << options.horizon << "]";
      throw std::invalid_argument(os.str());
    }
    h_max = std::max(h_max, h);
  }
  if (path.size() < 2) throw std::invalid_argument("evaluatePredictions: path needs >= 2 points");
  const Timestamp t0 = path.front().stamp;
  std::vector<double> times;
  std::vector<TPoint3D> points;
  for (const auto& p : path) {
    times.push_back(secondsBetween(t0, p.stamp));
    points.push_back(p.position);
  }
  const PiecewiseLinearTrajectory truth(times, points);
  if (truth.endTime() < eval.min_history + h_max) {
    std::ostringstream os;
    os << "evaluatePredictions: path lasts " << truth.endTime()
       << " s, less than min_history + horizon = " << eval.min_history + h_max << " s";
    throw std::invalid_argument(os.str());
  }

  struct Sums {
    std::size_t n = 0;
    double ade = 0, fde = 0, ade_cv = 0, fde_cv = 0;
  };
  std::vector<std::map<std::string, Sums>> sums(horizons.size());
  PredictionEvaluation out;
  std::vector<double> solve_times;
  std::size_t via_index = 0;
  double next_time = eval.min_history;
  PredictionInput in;
  in.esdf = &esdf;
  in.via_points = via_points;
  for (std::size_t i = 0; i < path.size(); ++i) {
    in.observations.push_back(path[i]);
    const double t = times[i];
    if (t + 1e-9 < next_time) continue;
    next_time = t + eval.prediction_period;
    in.via_point_index = via_index;
    in.t = path[i].stamp;
    const PredictionResult r = predictTarget(in, options);
    via_index = r.via_point_index;
    ++out.predictions;
    ++out.statuses[toString(r.status)];
    solve_times.push_back(r.solve_ms);
    out.max_solve_ms = std::max(out.max_solve_ms, r.solve_ms);
    if (r.trajectory.empty()) continue;

    // Constant velocity over the last observation_spacing (the observation nearest to it).
    const double back = options.observation_spacing > 0 ? options.observation_spacing : 1.0;
    std::size_t j = i;
    while (j > 0 && times[i] - times[j] < back) --j;
    if (j > 0 && std::abs(times[i] - times[j - 1] - back) < std::abs(times[i] - times[j] - back))
      --j;
    const TPoint3D v =
        j < i ? (points[i] - points[j]) * (1.0 / (times[i] - times[j])) : TPoint3D(0, 0, 0);

    for (std::size_t hi = 0; hi < horizons.size(); ++hi) {
      const double h = horizons[hi];
      if (t + h > truth.endTime()) continue;
      double ade = 0, ade_cv = 0, min_phi_cv = std::numeric_limits<double>::infinity();
      int n = 0;
      double err = 0, err_cv = 0;
      const int steps = std::max(1, static_cast<int>(std::lround(h / eval.error_step)));
      for (int k = 1; k <= steps; ++k) {
        const double tau = h * k / steps;
        const TPoint3D x = truth.position(t + tau);
        const TPoint3D cv = points[i] + v * tau;
        err = (r.trajectory.position(tau) - x).norm();
        err_cv = (cv - x).norm();
        ade += err;
        ade_cv += err_cv;
        min_phi_cv = std::min(min_phi_cv, esdf.distance(cv));
        ++n;
      }
      // Turning: the recorded direction over the horizon's last second differs from v by > kTurn.
      const TPoint3D late = truth.position(t + h) - truth.position(t + h - std::min(h, 1.0));
      const double cos_turn =
          late.norm() > 1e-6 && v.norm() > 1e-6
              ? (late.x * v.x + late.y * v.y + late.z * v.z) / (late.norm() * v.norm())
              : 1.0;
      const std::string shape = cos_turn < std::cos(kTurn) ? "turning" : "straight";
      std::vector<std::string> keys{"all", shape};
      if (min_phi_cv < eval.bend_clearance) keys.push_back("obstacle-bent");
      for (const std::string& key : keys) {
        Sums& s = sums[hi][key];
        ++s.n;
        s.ade += ade / n;
        s.ade_cv += ade_cv / n;
        s.fde += err;
        s.fde_cv += err_cv;
      }
    }
  }
  for (std::size_t hi = 0; hi < horizons.size(); ++hi)
    for (const char* key : {"all", "turning", "straight", "obstacle-bent"}) {
      HorizonErrors row;
      row.horizon = horizons[hi];
      row.subset = key;
      const auto it = sums[hi].find(key);
      if (it != sums[hi].end() && it->second.n > 0) {
        const Sums& s = it->second;
        row.cases = s.n;
        row.ade = s.ade / s.n;
        row.fde = s.fde / s.n;
        row.ade_cv = s.ade_cv / s.n;
        row.fde_cv = s.fde_cv / s.n;
      }
      out.rows.push_back(row);
    }
  out.median_solve_ms = median(solve_times);
  return out;
}

}  // namespace cinechaser
