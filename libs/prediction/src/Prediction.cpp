// Orchestration of one prediction (paper §III): clean and sample the observations, advance
// the via-point, build the initial path, solve eq. (1), allot times (eq. 7), interpolate (eq. 8).
#include <cinechaser/core/OrientedBox.h>
#include <cinechaser/prediction/Prediction.h>
#include <cinechaser/prediction/PredictionCost.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "PathProblem.h"

namespace cinechaser {
namespace {

using mrpt::math::TPoint3D;
using Vec3 = Eigen::Vector3d;

constexpr double kTimeEps = 1e-9;  // [s] knots closer than this are merged

std::string str(const TPoint3D& p) {
  std::ostringstream os;
  os << "(" << p.x << ", " << p.y << ", " << p.z << ")";
  return os.str();
}

class Report {
 public:
  explicit Report(PredictionResult& r) : r_(r) {}
  /// Records an outcome; the first one recorded sets the status.
  void note(PredictionStatus s, const std::string& text) {
    if (r_.status == PredictionStatus::kOk) r_.status = s;
    append(text);
  }
  /// The status that decides the result (a hold) overrides earlier notes.
  void force(PredictionStatus s, const std::string& text) {
    r_.status = s;
    append(text);
  }
  /// Records a problem that the forecast works around.
  void warn(PredictionWarningCode code, const std::string& text) {
    r_.warnings.push_back({code, text});
  }

 private:
  void append(const std::string& text) {
    if (!r_.message.empty()) r_.message += "; ";
    r_.message += text;
  }
  PredictionResult& r_;
};

void makeHold(PredictionResult& r, const TPoint3D& p, const Esdf& esdf, double horizon) {
  r.path = {p};
  r.knot_times = {0.0};
  r.num_observation_points = 0;
  r.fixed_points.clear();
  r.trajectory = PiecewiseLinearTrajectory({0.0, horizon}, {p, p});
  r.min_clearance = esdf.distance(p);
  r.converged = true;
}

double stepLength(const Vec3& a, const Vec3& b, bool planar) {
  return planar ? (a - b).head<2>().norm() : (a - b).norm();
}

// Indices (into the sorted, distinct observations) of up to n_o observations ending with the
// latest, each the one closest to latest - k * s with s = min(spacing, span / (n_o - 1)).
std::vector<std::size_t> sampleObservations(const TimedPoints& obs, int n_o, double spacing) {
  const std::size_t last = obs.size() - 1;
  std::vector<std::size_t> picks{last};
  if (spacing <= 0) {
    for (std::size_t k = 1; k < static_cast<std::size_t>(n_o) && k <= last; ++k)
      picks.push_back(last - k);
  } else {
    const double span = secondsBetween(obs.front().stamp, obs.back().stamp);
    const double s = std::min(spacing, span / (n_o - 1));
    for (int k = 1; k < n_o && picks.back() > 0; ++k) {
      const Timestamp target = addSeconds(obs.back().stamp, -k * s);
      const auto end = obs.begin() + static_cast<std::ptrdiff_t>(picks.back());
      auto it = std::lower_bound(obs.begin(), end, target,
                                 [](const TimedPoint& a, Timestamp b) { return a.stamp < b; });
      std::size_t best = static_cast<std::size_t>(std::min(it, end - 1) - obs.begin());
      if (it != obs.begin()) {
        const std::size_t before = static_cast<std::size_t>(it - obs.begin()) - 1;
        if (std::abs(secondsBetween(obs[before].stamp, target)) <=
            std::abs(secondsBetween(obs[best].stamp, target)))
          best = before;
      }
      picks.push_back(best);
    }
  }
  std::reverse(picks.begin(), picks.end());
  return picks;
}

// Moves p up the ESDF gradient until phi >= clearance (or phi > 0 at a local maximum).
bool moveOutOfObstacle(const Esdf& esdf, TPoint3D& p, double clearance, bool planar) {
  const double res = esdf.geometry().resolution;
  for (int it = 0; it < 1000; ++it) {
    Vec3 g;
    const double phi = esdf.distanceAndGradient(p, &g);
    if (phi >= clearance) return true;
    if (planar) g.z() = 0;
    if (g.norm() < 1e-9) {  // a ridge or the centre of a symmetric obstacle: probe the axes
      double best = -std::numeric_limits<double>::infinity();
      for (int a = 0; a < (planar ? 2 : 3); ++a)
        for (double sign : {1.0, -1.0}) {
          Vec3 d = Vec3::Zero();
          d[a] = sign;
          const double v = esdf.distance(toTPoint(toEigen(p) + d * res));
          if (v > best) {
            best = v;
            g = d;
          }
        }
      if (!(best > phi)) return phi > 0;
    }
    p = toTPoint(toEigen(p) + g.normalized() * std::min(clearance - phi, 0.5 * res));
  }
  return esdf.distance(p) > 0;
}

}  // namespace

bool viaPointReached(const TPoint3D& position, const TPoint3D& via_point,
                     const PredictionOptions& options) {
  return isFinite(via_point) && stepLength(toEigen(position), toEigen(via_point), options.planar) <=
                                    options.via_point_radius;
}

std::size_t advanceViaPoints(const TPoint3D& position, const std::vector<TPoint3D>& via_points,
                             std::size_t index, const PredictionOptions& options) {
  while (index < via_points.size() && viaPointReached(position, via_points[index], options))
    ++index;
  return index;
}

PredictionResult predictTarget(const PredictionInput& in, const PredictionOptions& opt) {
  if (in.esdf == nullptr || in.esdf->empty())
    throw std::invalid_argument("predictTarget: input.esdf must point to a non-empty Esdf");
  if (in.via_point_index > in.via_points.size()) {
    std::ostringstream os;
    os << "predictTarget: via_point_index = " << in.via_point_index
       << " exceeds via_points.size() = " << in.via_points.size();
    throw std::invalid_argument(os.str());
  }
  opt.validate("prediction");
  const Esdf& esdf = *in.esdf;
  const double H = opt.horizon;
  const bool planar = opt.planar;

  PredictionResult res;
  res.reference_time = in.t;
  res.via_point_index = in.via_point_index;
  Report report(res);

  // 1. Usable observations: finite, sorted by time, one per timestamp (the last one given).
  TimedPoints obs;
  obs.reserve(in.observations.size());
  std::size_t non_finite = 0;
  for (const auto& o : in.observations) {
    if (isFinite(o.position))
      obs.push_back(o);
    else
      ++non_finite;
  }
  if (non_finite > 0)
    report.warn(
        PredictionWarningCode::kDroppedObservations,
        "dropped " + std::to_string(non_finite) + " observation(s) with NaN/Inf coordinates");
  std::stable_sort(obs.begin(), obs.end(),
                   [](const TimedPoint& a, const TimedPoint& b) { return a.stamp < b.stamp; });
  std::size_t duplicates = 0;
  {
    TimedPoints distinct;
    for (const auto& o : obs) {
      if (!distinct.empty() && distinct.back().stamp == o.stamp) {
        distinct.back() = o;
        ++duplicates;
      } else {
        distinct.push_back(o);
      }
    }
    obs.swap(distinct);
  }
  if (duplicates > 0 && obs.size() >= 2)
    report.warn(
        PredictionWarningCode::kMergedTimestamps,
        "merged " + std::to_string(duplicates) + " observation(s) with a repeated timestamp");

  const std::size_t M = in.via_points.size();
  std::size_t idx = in.via_point_index;
  auto advance = [&](const TimedPoint& o) {
    idx = advanceViaPoints(o.position, in.via_points, idx, opt);
  };

  if (obs.empty()) {
    report.force(PredictionStatus::kTooFewObservations, "no usable observation: no forecast");
    return res;
  }
  if (obs.size() == 1) {
    advance(obs.front());
    res.via_point_index = idx;
    res.via_points_advanced = idx - in.via_point_index;
    res.observations_used = obs;
    if (duplicates > 0)
      report.force(
          PredictionStatus::kEqualTimestamps,
          "all " + std::to_string(duplicates + 1) + " observations share one timestamp: hold");
    else
      report.force(PredictionStatus::kTooFewObservations, "a single observation: hold");
    makeHold(res, obs.front().position, esdf, H);
    return res;
  }

  // 2. Sample N_o observations; observed mean speed (eq. 7) and mean step.
  const std::vector<std::size_t> picks =
      sampleObservations(obs, opt.num_observations, opt.observation_spacing);
  const std::size_t n_obs = picks.size();
  for (std::size_t k : picks) res.observations_used.push_back(obs[k]);
  const TimedPoints& samples = res.observations_used;
  double travelled = 0;
  for (std::size_t k = 1; k < n_obs; ++k)
    travelled += stepLength(toEigen(samples[k - 1].position), toEigen(samples[k].position), planar);
  const double span = secondsBetween(samples.front().stamp, samples.back().stamp);
  const double v_avg = travelled / span;
  const double mean_step = travelled / static_cast<double>(n_obs - 1);
  res.mean_speed = v_avg;
  for (std::size_t n = 1; n <= n_obs; ++n)
    res.observation_weights.push_back(std::exp(opt.gamma * n));

  // 3. Via-point progress over the sampled window, in time order.
  for (const auto& o : obs)
    if (o.stamp >= samples.front().stamp) advance(o);
  res.via_point_index = idx;
  res.via_points_advanced = idx - in.via_point_index;

  const TPoint3D latest = samples.back().position;
  if (!(v_avg >= opt.stationary_speed)) {
    std::ostringstream os;
    os << "observed mean speed " << v_avg << " m/s is below stationary_speed "
       << opt.stationary_speed << ": hold";
    report.force(PredictionStatus::kStationaryTarget, os.str());
    makeHold(res, latest, esdf, H);
    return res;
  }
  if (M > 0 && idx == M) {
    report.force(PredictionStatus::kFinalViaPointReached,
                 "the last via-point has been passed: hold");
    makeHold(res, latest, esdf, H);
    return res;
  }

  // 4. Recency-weighted linear regression x(t) = a + b t (t relative to the latest sample).
  std::vector<double> ts(n_obs);
  double S0 = 0, S1 = 0, S2 = 0;
  Vec3 Sx = Vec3::Zero(), Stx = Vec3::Zero();
  for (std::size_t n = 0; n < n_obs; ++n) {
    ts[n] = secondsBetween(samples.back().stamp, samples[n].stamp);
    const double w = res.observation_weights[n];
    const Vec3 x = toEigen(samples[n].position);
    S0 += w;
    S1 += w * ts[n];
    S2 += w * ts[n] * ts[n];
    Sx += w * x;
    Stx += w * ts[n] * x;
  }
  const double det = S0 * S2 - S1 * S1;
  Vec3 a = (S2 * Sx - S1 * Stx) / det;
  Vec3 b = (S0 * Stx - S1 * Sx) / det;
  const double h = Sx.z() / S0;  // recency-weighted mean height
  if (planar) {
    a.z() = h;
    b.z() = 0;
  }
  res.planar_height = planar ? h : 0.0;

  for (std::size_t n = 0; n < n_obs; ++n) {
    if (esdf.distance(samples[n].position) < 0) {
      report.warn(PredictionWarningCode::kObservationInObstacle,
                  "observation " + std::to_string(n + 1) + " at " + str(samples[n].position) +
                      " lies inside an obstacle (phi < 0)");
      break;
    }
  }

  // 5. Via-points on the path: g, then the next ones while the straight-line distance from
  //    the latest observation stays within the horizon.
  PathProblem pp;
  pp.esdf = &esdf;
  pp.epsilon = opt.obstacle_epsilon;
  pp.rho = opt.rho;
  pp.planar = planar;
  pp.weights = res.observation_weights;
  for (const auto& s : samples) pp.observations.push_back(toEigen(s.position));
  for (std::size_t n = 0; n < n_obs; ++n) {
    pp.z.push_back(a + b * ts[n]);
    pp.fixed.push_back(0);
  }

  const double reach = v_avg * (std::max(0.0, secondsBetween(samples.back().stamp, in.t)) + H);
  std::vector<Vec3> anchors;
  {
    Vec3 prev = pp.z.back();
    double along = 0;
    for (std::size_t j = idx; j < M; ++j) {
      TPoint3D g = in.via_points[j];
      if (planar) g.z = h;
      const std::string which = "via-point " + std::to_string(j) + " " + str(in.via_points[j]);
      if (!isFinite(g)) {
        report.note(PredictionStatus::kInvalidViaPoint,
                    which + " is not finite; the path ends before it");
        break;
      }
      if (!esdf.contains(g)) {
        report.note(PredictionStatus::kViaPointOutsideMap,
                    which + " lies outside the map; the path ends before it");
        break;
      }
      if (esdf.distance(g) < 0) {
        TPoint3D moved = g;
        if (!moveOutOfObstacle(esdf, moved, opt.obstacle_epsilon, planar)) {
          report.note(
              PredictionStatus::kViaPointInObstacle,
              which + " lies inside an obstacle and cannot be moved out; the path ends before it");
          break;
        }
        report.warn(PredictionWarningCode::kViaPointMoved,
                    which + " lies inside an obstacle; moved to " + str(moved));
        g = moved;
      }
      anchors.push_back(toEigen(g));
      along += stepLength(prev, anchors.back(), planar);
      prev = anchors.back();
      if (along >= reach) break;
    }
  }
  if (M == 0)
    report.note(PredictionStatus::kNoViaPoints,
                "no via-points: extrapolating with eq. (1) without g");
  res.via_points_used = anchors.size();

  // 6. Future points of the initial guess.
  const int n_future_min = opt.num_path_points - opt.num_observations;
  const int cap = std::max(1, opt.max_path_points - static_cast<int>(n_obs));
  const Vec3 z_last = pp.z.back();
  if (!anchors.empty()) {
    const double d = opt.future_spacing * mean_step;
    std::vector<int> m(anchors.size());
    Vec3 prev = z_last;
    int total = 0;
    for (std::size_t j = 0; j < anchors.size(); ++j) {
      const double L = stepLength(prev, anchors[j], planar);
      m[j] = d > 0 ? std::max(1, static_cast<int>(std::lround(L / d))) : n_future_min;
      total += m[j];
      prev = anchors[j];
    }
    // At least N_T - N_o future points in all (on the last segment, so that a g closer than one
    // step does not squeeze points in front of it).
    if (total < n_future_min) {
      m.back() += n_future_min - total;
      total = n_future_min;
    }
    while (total > cap && anchors.size() > 1 && total - m.back() >= cap) {
      total -= m.back();
      m.pop_back();
      anchors.pop_back();
    }
    if (total > cap) {
      int scaled = 0;
      for (auto& mj : m) {
        mj = std::max(1, static_cast<int>(std::floor(mj * static_cast<double>(cap) / total)));
        scaled += mj;
      }
      total = scaled;
    }
    res.via_points_used = anchors.size();
    // Points one spacing d apart from the segment's start, the last step (to the via-point)
    // between d/2 and 3d/2: the second differences vanish on a straight segment except at its end.
    prev = z_last;
    for (std::size_t j = 0; j < anchors.size(); ++j) {
      const Vec3 seg = anchors[j] - prev;
      const double L = seg.norm();
      const double rest = L - (m[j] - 1) * d;  // the last step when the others are d
      const double step =
          d > 0 && rest >= 0 && rest <= 1.5 * d ? d : L / m[j];  // else: capped, uniform
      for (int i = 1; i <= m[j]; ++i) {
        pp.z.push_back(i == m[j] || L < 1e-9 ? anchors[j] : Vec3(prev + seg * (step * i / L)));
        pp.fixed.push_back(i == m[j] ? 1 : 0);
        if (i == m[j]) res.fixed_points.push_back(pp.z.size() - 1);
      }
      prev = anchors[j];
    }
  } else {
    Vec3 u = b;
    if (u.norm() < 1e-9) u = pp.observations.back() - pp.observations.front();
    if (planar) u.z() = 0;
    if (u.norm() < 1e-9) {
      report.force(PredictionStatus::kStationaryTarget, "no net motion to extrapolate: hold");
      makeHold(res, latest, esdf, H);
      return res;
    }
    u.normalize();
    const int m =
        std::min(cap, std::max(n_future_min, static_cast<int>(std::ceil(reach / mean_step)) + 1));
    for (int i = 1; i <= m; ++i) {
      pp.z.push_back(z_last + u * (mean_step * i));
      pp.fixed.push_back(0);
    }
  }

  // 7. Initial guess: the better (by eq. 1) of the line above and the minimiser of the
  //    observation and smoothness terms alone; then solve eq. (1).
  res.initial_cost = evaluateCost(pp, pp.z);
  bool prior_is_optimal = false;
  {
    std::vector<Vec3> prior = priorOptimum(pp);
    const PredictionCost prior_cost = evaluateCost(pp, prior);
    if (prior_cost.total() <=
        res.initial_cost.total() + 1e-12) {  // ties (rounding): take the minimiser
      pp.z.swap(prior);
      res.initial_cost = prior_cost;
      // With every free point clear of the CHOMP band, the prior's minimiser minimises eq. (1).
      prior_is_optimal = true;
      for (std::size_t k = 0; k < pp.z.size() && prior_is_optimal; ++k)
        prior_is_optimal = pp.fixed[k] || esdf.distance(toTPoint(pp.z[k])) >= opt.obstacle_epsilon;
    }
  }
  PathSolveStats stats;
  if (prior_is_optimal)
    stats.converged = true;
  else if (opt.solver == PredictionSolver::kCovariant)
    stats = solveCovariant(pp, opt);
  else
    stats = solveWithCeres(pp, opt);
  res.iterations = stats.iterations;
  res.solve_ms = 1e3 * stats.solve_time;
  res.converged = stats.converged;
  res.cost = evaluateCost(pp, pp.z);
  res.num_observation_points = n_obs;

  // 8. Times (eq. 7) and the forecast over [0, H] (eq. 8).
  res.min_clearance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < pp.z.size(); ++k) {
    const TPoint3D zk = toTPoint(pp.z[k]);
    res.path.push_back(zk);
    res.min_clearance = std::min(res.min_clearance, esdf.distance(zk));
    if (k < n_obs)
      res.knot_times.push_back(secondsBetween(in.t, samples[k].stamp));
    else
      res.knot_times.push_back(res.knot_times.back() +
                               stepLength(pp.z[k - 1], pp.z[k], planar) / v_avg);
  }
  std::vector<double> kt;
  std::vector<TPoint3D> kp;
  for (std::size_t k = 0; k < res.path.size(); ++k) {
    if (!kt.empty() && res.knot_times[k] <= kt.back() + kTimeEps) continue;
    kt.push_back(res.knot_times[k]);
    kp.push_back(res.path[k]);
  }
  const PiecewiseLinearTrajectory full(kt, kp);
  std::vector<double> tt{0.0};
  std::vector<TPoint3D> tp{full.position(0.0)};
  for (std::size_t k = 0; k < kt.size(); ++k) {
    if (kt[k] > kTimeEps && kt[k] < H - kTimeEps) {
      tt.push_back(kt[k]);
      tp.push_back(kp[k]);
    }
  }
  tt.push_back(H);
  tp.push_back(full.position(H));
  res.trajectory = PiecewiseLinearTrajectory(tt, tp);

  if (res.status == PredictionStatus::kOk && !res.converged)
    report.note(PredictionStatus::kNotConverged, "solver stopped after " +
                                                     std::to_string(res.iterations) +
                                                     " iterations without converging");
  return res;
}

}  // namespace cinechaser
