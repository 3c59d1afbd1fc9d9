#include <cinechaser/preplanning/Preplanner.h>
#include <cinechaser/world/SegmentClearance.h>
#include <cinechaser/world/Visibility.h>

#include <cinechaser/world/TrilinearSegment.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace cinechaser {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Box certification budget (phi evaluations per box).
constexpr std::size_t kBoxBudget = 50000;
/// [m] stage A (the upper bound) keeps the nodes within this of d_des.
constexpr double kBandDistance = 0.5;
/// Times a corridor box is narrowed (halved) before giving up its certification.
constexpr int kMaxBoxHalvings = 4;
/// Intervals of the samples at which an edge's framing window and distance are checked.
constexpr int kFramingSamples = 8;
/// Share of the wall-clock budget given to the search; the rest is for the corridors.
constexpr double kSearchShare = 0.85;
/// Share of the remaining budget a constraint level may use before the next relaxation.
constexpr double kLevelShare = 0.5;
/// The greedy dive evaluates at most this many exact edges per layer once it has one.
constexpr int kDiveEvaluations = 24;
/// The dive scans at most this many layers in all (the first pass and its backtracking).
constexpr int kDiveExpansions = 8;
/// The coarse pass (every second lattice point) runs when d_max spans at least this many steps.
constexpr int kCoarseMinRadius = 6;
/// Distance from a window's sine within which edgeFramed decides by asin itself.
constexpr double kSineMargin = 1e-12;
constexpr double kHalfPi = 1.5707963267948966;
/// Relative margin of the proven-bound tests (keeps the incumbent's own path when bounds tie).
constexpr double kBoundMargin = 1e-9;

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Hard budget of one search: a wall-clock deadline and/or a number of work units.
class Budget {
 public:
  Budget() = default;
  Budget(std::optional<Clock::time_point> deadline, std::size_t work_limit)
      : deadline_(deadline), work_limit_(work_limit) {}
  void spend(std::size_t w = 1) { work_ += w; }
  /// The next constraint level may use `share` of what is left (1: all of it) once armed.
  void startLevel(double share) {
    level_share_ = share;
    level_expired_ = false;
    level_deadline_.reset();
    level_work_limit_ = 0;
  }
  /// Applies the level's share from now on (its dive found no path).
  void armLevel() {
    if (exhausted_ || level_share_ >= 1.0) return;
    if (deadline_) {
      const auto now = Clock::now();
      level_deadline_ =
          now + std::chrono::duration_cast<Clock::duration>(level_share_ * (*deadline_ - now));
    }
    if (work_limit_ > 0 && work_ < work_limit_)
      level_work_limit_ = work_ + static_cast<std::size_t>(level_share_ * (work_limit_ - work_));
  }
  /// True, and true from then on (for the level), once the level's or the whole deadline or
  /// work limit is passed.
  bool exhausted() {
    // One clock reading for both deadlines, and none when neither is still to be checked.
    const bool timed = (!exhausted_ && deadline_) || (!level_expired_ && level_deadline_);
    const Clock::time_point now = timed ? Clock::now() : Clock::time_point{};
    if (!exhausted_)
      exhausted_ = (work_limit_ > 0 && work_ >= work_limit_) || (deadline_ && now >= *deadline_);
    if (!level_expired_)
      level_expired_ = (level_work_limit_ > 0 && work_ >= level_work_limit_) ||
                       (level_deadline_ && now >= *level_deadline_);
    return exhausted_ || level_expired_;
  }
  bool wasExhausted() const { return exhausted_ || level_expired_; }
  /// The whole budget is spent (not only the level's share).
  bool spent() {
    exhausted();
    return exhausted_;
  }
  std::size_t work() const { return work_; }

 private:
  std::optional<Clock::time_point> deadline_, level_deadline_;
  std::size_t work_limit_ = 0, level_work_limit_ = 0;
  double level_share_ = 1.0;
  std::size_t work_ = 0;
  bool exhausted_ = false, level_expired_ = false;
};

double sq(double v) { return v * v; }

Eigen::Vector3d eig(const mrpt::math::TPoint3D& p) { return {p.x, p.y, p.z}; }

bool finitePoint(const mrpt::math::TPoint3D& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

double phiAt(const Esdf& esdf, const Eigen::Vector3d& p) {
  const double q[3] = {p.x(), p.y(), p.z()};
  return esdf.distance<double>(q);
}

/// psi(x_c; x_p) by visibility().
double psiOf(const Esdf& esdf, const Eigen::Vector3d& x_c, const Eigen::Vector3d& x_p) {
  return visibility(esdf, toTPoint(x_c), toTPoint(x_p));
}

/// Gauss-Legendre nodes and weights on [0, 1].
void gaussLegendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = 0.0;
      for (int j = 0; j < n; ++j) {
        const double p2 = p1;
        p1 = p0;
        p0 = ((2.0 * j + 1.0) * z * p1 - j * p2) / (j + 1.0);
      }
      dp = n * (z * p0 - p1) / (z * z - 1.0);
      const double dz = p0 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    x[i] = 0.5 * (1.0 - z);
    w[i] = 1.0 / ((1.0 - z * z) * dp * dp);
  }
}

/// Constraints of one relaxation level.
struct Level {
  PreplanStatus status;
  double threshold;  ///< psi a candidate must exceed
  double d_l, d_u;
  double psi_floor;   ///< lattice psi is clamped from below to this (-inf: not clamped)
  bool edge_framing;  ///< edges keep the framing window and d_l at every sample (footage)
};

/// World-anchored lattice: local point (i, j, k) is resolution * (lo + (i, j, k)).
struct Lattice {
  double h = 0;
  int lo[3] = {0, 0, 0};
  int n[3] = {0, 0, 0};
  std::size_t size() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) * (j + static_cast<std::size_t>(n[1]) * k);
  }
  Eigen::Vector3d point(int i, int j, int k) const {
    return h * Eigen::Vector3d(lo[0] + i, lo[1] + j, lo[2] + k);
  }
  /// Trilinear geometry whose cell centres are the lattice points.
  GridGeometry geometry() const {
    GridGeometry g;
    g.resolution = h;
    g.min = {h * (lo[0] - 0.5), h * (lo[1] - 0.5), h * (lo[2] - 0.5)};
    g.nx = n[0], g.ny = n[1], g.nz = n[2];
    return g;
  }
};

/// Integral weights of the trilinear basis of the lattice along a lattice-to-lattice segment,
/// with lattice offsets (dx, dy, dz): they depend on the lattice step and the edge's offset
/// only, not on where the lattice is. The linear index offsets for the lattice rows in use
/// (`linear_n`: points per x row and per y column) are kept beside them and recomputed only
/// when those change.
struct GeometricStencil {
  bool built = false;
  std::vector<std::array<int, 3>> offset;  ///< (dx, dy, dz) from the tail point
  std::vector<double> weight;              ///< [m] sum of weights = segment length
  int linear_n[2] = {-1, -1};              ///< lattice n[0], n[1] of `linear`
  std::vector<std::int64_t> linear;        ///< linear index offsets from the tail point
};

/// Geometric stencils of every offset within radius R at lattice step h, kept from one preplan
/// to the next (of the same thread) while h and R stay the same.
struct StencilCache {
  double h = 0;
  int R = -1;
  std::vector<GeometricStencil> stencils;
  GeometricStencil& at(int dx, int dy, int dz) {
    return stencils[(dx + R) + (2 * R + 1) * ((dy + R) + (2 * R + 1) * (dz + R))];
  }
};
StencilCache& stencilCache(double h, int R) {
  thread_local StencilCache cache;
  if (cache.h != h || cache.R != R) {
    cache.h = h;
    cache.R = R;
    cache.stencils.assign(static_cast<std::size_t>(2 * R + 1) * (2 * R + 1) * (2 * R + 1),
                          GeometricStencil{});
  }
  return cache;
}

/// Lattice psi values of a thread's preplans, one array per target point (NaN: not evaluated
/// yet), kept allocated from one preplan to the next: a new lattice sets back to NaN only the
/// entries written since the last reset, instead of filling (and allocating) whole arrays.
struct PsiCache {
  std::vector<std::vector<float>> values;
  std::vector<std::vector<std::size_t>> written;  ///< per target, the entries set since reset
  /// Every entry of the first `size` of each of `targets` arrays is NaN afterwards.
  void reset(std::size_t targets, std::size_t size) {
    constexpr float kUnset = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t m = 0; m < written.size(); ++m) {
      for (const std::size_t idx : written[m]) values[m][idx] = kUnset;
      written[m].clear();
    }
    if (values.size() < targets) {
      values.resize(targets);
      written.resize(targets);
    }
    // Never shrunk: a smaller lattice uses the first entries, and the rest stay NaN.
    for (std::size_t m = 0; m < targets; ++m)
      if (values[m].size() < size) values[m].resize(size, kUnset);
  }
};
PsiCache& psiCache() {
  thread_local PsiCache cache;
  return cache;
}

struct LayerNodes {
  std::vector<Eigen::Vector3d> pos;
  std::vector<std::array<int, 3>> cell;
  std::vector<std::size_t> idx;
  std::vector<double> phi, psi, tracking, best;
  std::vector<double> consistency, framing;  ///< footage node terms
  std::vector<double> node;                  ///< tracking + consistency + framing
  std::vector<double> togo;                  ///< search = bounded: toGo() lower bound per node
  std::vector<int> pred;
  std::vector<signed char> vis_state;  ///< 1 visible, -1 psi <= threshold, 0 not checked yet
  std::size_t size() const { return pos.size(); }
  /// Empties the layer, keeping its arrays allocated.
  void clear() {
    pos.clear(), cell.clear(), idx.clear();
    phi.clear(), psi.clear(), tracking.clear(), best.clear();
    consistency.clear(), framing.clear(), node.clear(), togo.clear();
    pred.clear(), vis_state.clear();
  }
};

/// Terms of a lattice point as a candidate of one layer.
struct CandidateTerms {
  double phi = 0, tracking = 0, consistency = 0, framing = 0;
  double node() const { return tracking + consistency + framing; }
};
enum class CandidateReject { kNone, kElevation, kBounds, kClearance };

/// One step of the greedy dive's path.
struct DiveStep {
  Eigen::Vector3d pos;
  std::array<int, 3> cell;
  std::size_t idx = 0;
  double phi = 0, psi = 0;
  PreplanEdge edge;
};

/// A lattice point ranked by the dive: its proven bound without the framing term (>= 0),
/// before the phi test.
struct DiveRank {
  double key;
  int cell[3];
  double d;
};

/// An evaluated step of the dive with its cost so far + toGo, and its edge's clearance
/// (1 kept, -1 not kept, 0 not checked yet).
struct DiveOption {
  DiveStep step;
  double total = 0;
  int clearance = 0;
};

struct KeptEdge {
  mrpt::graphs::TNodeID from, to;
  PreplanEdge e;
};

class Planner {
 public:
  Planner(const PreplanInput& in, const PreplanOptions& o, Budget* budget)
      : in_(in), o_(o), budget_(budget) {
    bounded_ = o.search == PreplanOptions::Search::kBounded;
    col_ = in.collision;
    vis_ = in.visibility ? in.visibility : in.collision;
    v0_ = eig(in.chaser);
    targets_.push_back(eig(in.target_start ? *in.target_start : in.targets.front()));
    for (const auto& t : in.targets) targets_.push_back(eig(t));
    N_ = static_cast<int>(in.targets.size());
    paper_ = o.cost != PreplanOptions::CostVariant::kReferenceCode;
    mean_psi_ = !paper_ || (o.cost == PreplanOptions::CostVariant::kFootage &&
                            o.visibility_term == PreplanOptions::VisibilityTerm::kMean);
    // footage, mean: w_v / (visibility_length sqrt(mean psi products)), the paper's c_v of an
    // edge of that fixed length.
    w_v_ = mean_psi_ && paper_ ? o.w_v / o.visibility_length : o.w_v;
    const bool footage = o.cost == PreplanOptions::CostVariant::kFootage;
    elev_lo_ = o.elevation_min;
    elev_hi_ = o.elevation_max;
    if (footage && in.camera) {
      framed_ = true;
      const auto window = in.camera->depressionWindow();
      dep_lo_ = window.first;
      dep_hi_ = window.second;
      elev_lo_ = std::max(elev_lo_, dep_lo_);
      elev_hi_ = std::min(elev_hi_, dep_hi_);
      // The optical axis can take depressions in [pitch_lo, pitch_hi] + desiredDown.
      pitch_lo_ = (in.camera->gimbal ? in.camera->gimbal_pitch_min : in.camera->pitch_down) +
                  in.camera->desiredDown();
      pitch_hi_ = (in.camera->gimbal ? in.camera->gimbal_pitch_max : in.camera->pitch_down) +
                  in.camera->desiredDown();
      if (in.recovering) w_r_ = o.w_recovery;
    }
    // asin's range is [-pi/2, pi/2]: a window bound beyond it always or never holds.
    sin_dep_lo_ = dep_lo_ <= -kHalfPi ? -kInf : dep_lo_ > kHalfPi ? kInf : std::sin(dep_lo_);
    sin_dep_hi_ = dep_hi_ >= kHalfPi ? kInf : dep_hi_ < -kHalfPi ? -kInf : std::sin(dep_hi_);
    sin_elev_lo_ = std::sin(elev_lo_);
    sin_elev_hi_ = std::sin(elev_hi_);
    if (footage) w_m_ = o.w_m * o.w_v;
    if (footage && o.w_travel > 0 && forecastTurn() >= o.travel_turn) w_t_ = o.w_travel;
    // psi of v_0 for the aim point at the start: the motion gate's tail on source edges.
    if (w_m_ > 0 && o.motion_gate > 0) psi0_ = psiOf(*vis_, v0_, targets_.front());
    if (footage && !in.recovering) {
      w_c_ = o.w_c;
      for (const auto& q : in.previous)
        previous_.push_back(q ? std::optional<Eigen::Vector3d>(eig(*q)) : std::nullopt);
    }
    for (const auto& q : in.previous)
      follow_.push_back(q && finitePoint(*q) ? std::optional<Eigen::Vector3d>(eig(*q))
                                             : std::nullopt);
    exact_psi_ = o.psi_integration == PreplanOptions::PsiIntegration::kExact;
    if (exact_psi_) gaussLegendre(o.quadrature_points, gl_x_, gl_w_);
    for (const auto& t : targets_) psi_bound_.push_back(psiUpperBound(t));
  }

  /// Solves one relaxation level; false when some V_k is empty or there is no path, or when
  /// the budget ran out before any path was found (then budgetExhausted()).
  bool solve(const Level& lv, PreplanResult& res, std::string& why) {
    lv_ = lv;
    if (budget_ && budget_->exhausted()) {
      why = "the budget ran out before any path was found";
      return false;
    }
    const auto t0 = Clock::now();
    buildLattice();
    resetLayers();
    stats_.assign(N_, PreplanLayerStats{});
    kept_.clear();
    dive_.clear();
    upper_ = kInf;
    prepareEdgeBounds();
    edge_min_.assign(N_ + 1, 0.0);
    for (int k = 1; k <= N_; ++k) edge_min_[k] = edgeBoundMin(k);
    // Lower bound of every path: the bound from v_0 (layer 0) to the end.
    double lower = toGo(0, v0_);
    if (bounded_ && o_.prune_by_bounds) {
      const auto td = Clock::now();
      prepareStencils();
      incumbentDives();
      if (!std::isfinite(upper_) && budget_) budget_->armLevel();
      if (!std::isfinite(upper_) && !exhausted() && N_ >= 2 &&
          stencil_radius_ >= kCoarseMinRadius) {
        // No dive path: the feasibility pass on the coarse lattice first (8x fewer candidates).
        // A path it finds is a path of the fine lattice, the incumbent; finding none proves
        // nothing, and the fine pass below decides.
        const auto tf = Clock::now();
        stride_ = 2;
        std::string coarse_why;
        if (feasibilityPass(coarse_why) && std::isfinite(upper_)) {
          ++res.timings.feasibility_paths;
          ++res.timings.feasibility_coarse_paths;
          if (budget_) budget_->startLevel(1.0);
        }
        stride_ = 1;
        resetLayers();
        stats_.assign(N_, PreplanLayerStats{});
        kept_.clear();
        res.timings.feasibility_ms += msSince(tf);
      }
      if (!std::isfinite(upper_) && !exhausted()) {
        // No dive path: decide the level's feasibility without costs first.
        const auto tf = Clock::now();
        const bool feasible = feasibilityPass(why);
        res.timings.feasibility_ms += msSince(tf);
        if (!feasible) {
          res.timings.dive_ms += msSince(td);
          ++res.timings.feasibility_proofs;
          finishStats();
          res.layers = stats_;
          return false;
        }
        if (std::isfinite(upper_)) {
          ++res.timings.feasibility_paths;
          if (budget_) budget_->startLevel(1.0);
        }
      }
      if (std::isfinite(upper_) && N_ >= 2 && stencil_radius_ >= kCoarseMinRadius) coarsePass();
      res.timings.dive_ms += msSince(td);
    }
    res.incumbent_cost = upper_;
    for (int k = 1; k <= N_ && !exhausted(); ++k) buildCandidates(k);
    res.timings.candidates_ms += msSince(t0);
    const auto t1 = Clock::now();
    if (exhausted()) return budgetResult(res, lower, why, t1);
    for (int k = 1; k <= N_; ++k) {
      if (layers_[k].size() == 0) {
        why = emptyLayer(k);
        res.timings.graph_ms += msSince(t1);
        finishStats();
        res.layers = stats_;
        return false;
      }
    }
    firstLayer();
    if (exhausted()) return budgetResult(res, lower, why, t1);
    if (o_.prune_by_bounds && N_ >= 2 && !std::isfinite(upper_) && o_.w_d > 0) {
      // Stage A (search = exhaustive, or no dive path): the same exact DP restricted to nodes
      // near d_des gives a feasible path, whose cost bounds the optimum from above (its stats
      // and edges are not kept).
      const std::vector<PreplanLayerStats> saved = stats_;
      const std::size_t saved_edges = kept_.size();
      band_ = o_.w_d * kBandDistance * kBandDistance;
      for (int k = 2; k <= N_; ++k) connectLayer(k, true);
      for (double b : layers_[N_].best) upper_ = std::min(upper_, b);
      stats_ = saved;
      kept_.resize(saved_edges);
    }
    if (o_.prune_by_bounds && N_ >= 2 && std::isfinite(upper_)) computeCostToGo();
    for (int k = 2; k <= N_; ++k) {
      if (!connectLayer(k, false)) {
        // Layers 1..k-1 are final: every path cheaper than the incumbent runs through one of
        // their reachable nodes, at its best cost plus at least its toGo bound.
        const LayerNodes& P = layers_[k - 1];
        double frontier = kInf;
        for (std::size_t i = 0; i < P.size(); ++i)
          if (std::isfinite(P.best[i])) frontier = std::min(frontier, P.best[i] + P.togo[i]);
        return budgetResult(res, std::max(lower, frontier), why, t1);
      }
    }
    res.timings.graph_ms += msSince(t1);
    finishStats();
    res.layers = stats_;
    const auto t2 = Clock::now();
    const LayerNodes& last = layers_[N_];
    int best = -1;
    for (std::size_t j = 0; j < last.size(); ++j)
      if (std::isfinite(last.best[j]) && (best < 0 || last.best[j] < last.best[best]))
        best = static_cast<int>(j);
    if (best < 0) {
      why = "no path through the layered graph";
      res.timings.search_ms += msSince(t2);
      return false;
    }
    // Back-tracking.
    std::vector<int> chain(N_ + 1, -1);
    chain[N_] = best;
    for (int k = N_; k >= 2; --k) chain[k - 1] = layers_[k].pred[chain[k]];
    clearPath(res);
    for (int k = 1; k <= N_; ++k) {
      const LayerNodes& L = layers_[k];
      const int j = chain[k];
      addStep(res, L.pos[j], L.psi[j],
              k == 1 ? edgeFromSource(j) : edgeBetween(k, chain[k - 1], j));
    }
    res.cost = last.best[best];
    res.lower_bound = res.cost;
    res.budget_limited = false;
    if (o_.keep_graph) exportGraph(res, chain);
    res.timings.search_ms += msSince(t2);
    return true;
  }

  /// True once the budget (if any) is spent.
  bool exhausted() const { return budget_ && budget_->wasExhausted(); }

  /// Empty layers 0..N (their arrays kept allocated between levels and passes).
  void resetLayers() {
    layers_.resize(N_ + 1);
    for (LayerNodes& L : layers_) L.clear();
  }

 private:
  static void clearPath(PreplanResult& res) {
    res.viewpoints.clear();
    res.edge_costs.clear();
    res.viewpoint_visibility.clear();
    res.terms = PreplanCostTerms{};
  }
  static void addStep(PreplanResult& res, const Eigen::Vector3d& v, double psi,
                      const PreplanEdge& e) {
    res.viewpoints.push_back(toTPoint(v));
    res.viewpoint_visibility.push_back(psi);
    res.edge_costs.push_back(e);
    res.terms.interval += e.interval;
    res.terms.visibility += e.visibility;
    res.terms.tracking += e.tracking;
    res.terms.consistency += e.consistency;
    res.terms.framing += e.framing;
    res.terms.motion += e.motion;
  }

  /// The budget stopped the search: the incumbent (the dive's path) with the proven lower
  /// bound `lower`, or false when there is none.
  bool budgetResult(PreplanResult& res, double lower, std::string& why, Clock::time_point t1) {
    res.timings.graph_ms += msSince(t1);
    finishStats();
    res.layers = stats_;
    if (dive_.empty()) {
      why = "the budget ran out before any path was found";
      return false;
    }
    clearPath(res);
    for (const DiveStep& st : dive_) addStep(res, st.pos, st.psi, st.edge);
    res.cost = upper_;
    res.lower_bound = std::min(lower, upper_);
    res.budget_limited = true;
    res.nodes.clear();
    res.graph.clearEdges();
    res.optimal_path.clear();
    return true;
  }

 public:
  std::size_t psiEvaluations() const { return psi_evals_; }
  std::size_t exactClearanceChecks() const { return clear_stats_.by_exact; }
  std::size_t previousDives() const { return follow_dives_; }
  std::size_t previousIncumbents() const { return follow_wins_; }
  std::size_t diveBacktracks() const { return backtracks_; }

 private:
  // ---------------------------------------------------------------- lattice and psi
  void buildLattice() {
    const double h = o_.resolution;
    const double s_lo = std::sin(elev_lo_), s_hi = std::sin(std::max(elev_lo_, elev_hi_));
    const double z_lo = std::min(lv_.d_l * s_lo, lv_.d_u * s_lo),
                 z_hi = std::max(lv_.d_l * s_hi, lv_.d_u * s_hi);
    Eigen::Vector3d lo = v0_, hi = v0_;
    for (int k = 1; k <= N_; ++k) {
      const Eigen::Vector3d& t = targets_[k];
      lo = lo.cwiseMin(Eigen::Vector3d(t.x() - lv_.d_u, t.y() - lv_.d_u, t.z() + z_lo));
      hi = hi.cwiseMax(Eigen::Vector3d(t.x() + lv_.d_u, t.y() + lv_.d_u, t.z() + z_hi));
    }
    Lattice L;
    L.h = h;
    for (int a = 0; a < 3; ++a) {
      L.lo[a] = static_cast<int>(std::floor(lo[a] / h)) - 1;
      L.n[a] = static_cast<int>(std::ceil(hi[a] / h)) + 1 - L.lo[a] + 1;
    }
    const bool same =
        L.h == lat_.h && std::equal(L.lo, L.lo + 3, lat_.lo) && std::equal(L.n, L.n + 3, lat_.n);
    if (!same) {
      lat_ = L;
      geom_ = lat_.geometry();
      psi_cache_.reset(targets_.size(), lat_.size());
    }
  }

  /// Upper bound of psi(x; t) over all x: psi includes the voxels at t (0 when unknown).
  double psiUpperBound(const Eigen::Vector3d& t) const {
    const GridGeometry& g = vis_->geometry();
    if (!vis_->contains(toTPoint(t))) return kInf;
    const double eps = 1e-9 * std::max(1.0, g.resolution);
    double m = -kInf;
    for (int c = 0; c < 8; ++c) {
      const mrpt::math::TPoint3D q{t.x() + ((c & 1) ? eps : -eps), t.y() + ((c & 2) ? eps : -eps),
                                   t.z() + ((c & 4) ? eps : -eps)};
      const auto cell = g.cellOf(q);
      const int i = std::clamp(cell[0], 0, g.nx - 1), j = std::clamp(cell[1], 0, g.ny - 1),
                k = std::clamp(cell[2], 0, g.nz - 1);
      m = std::max(m, static_cast<double>(vis_->cellDistance(i, j, k)));
    }
    return m;
  }

  /// Raw psi at a lattice point for target m (evaluated once, then cached).
  double rawPsi(int m, std::size_t idx, int i, int j, int k) {
    float& v = psi_cache_.values[m][idx];
    if (std::isnan(v)) {
      v = static_cast<float>(psiOf(*vis_, lat_.point(i, j, k), targets_[m]));
      psi_cache_.written[m].push_back(idx);
      ++psi_evals_;
      if (budget_) budget_->spend();
    }
    return v;
  }
  double rawPsi(int m, std::size_t idx) {
    // The lattice coordinates (three integer divisions) only when the value is not cached.
    if (const float v = psi_cache_.values[m][idx]; !std::isnan(v)) return v;
    const int i = static_cast<int>(idx % lat_.n[0]);
    const int j = static_cast<int>((idx / lat_.n[0]) % lat_.n[1]);
    const int k = static_cast<int>(idx / (static_cast<std::size_t>(lat_.n[0]) * lat_.n[1]));
    return rawPsi(m, idx, i, j, k);
  }
  double fieldPsi(int m, std::size_t idx) { return std::max(rawPsi(m, idx), lv_.psi_floor); }
  double exactPsi(int m, const Eigen::Vector3d& x) {
    ++psi_evals_;
    if (budget_) budget_->spend();
    return std::max(psiOf(*vis_, x, targets_[m]), lv_.psi_floor);
  }

  // ---------------------------------------------------------------- candidates
  /// Tests lattice point p (at distance d in [d_l, d_u] of x^_{p,k}) as a candidate of layer k
  /// (all but visibility) and gives its node terms.
  CandidateReject candidateAt(int k, const Eigen::Vector3d& p, double d, CandidateTerms& c) const {
    const Eigen::Vector3d& t = targets_[k];
    const double se = (p.z() - t.z()) / d;
    if (se < sin_elev_lo_ || se > sin_elev_hi_) return CandidateReject::kElevation;
    if (!col_->contains(toTPoint(p)) || p.z() < o_.min_altitude || p.z() > o_.max_altitude)
      return CandidateReject::kBounds;
    c.phi = phiAt(*col_, p);
    if (c.phi < o_.r_safe) return CandidateReject::kClearance;
    c.tracking = o_.w_d * sq(d - o_.d_des);
    const Eigen::Vector3d* prev = previousAt(k);
    c.consistency = prev ? w_c_ * (p - *prev).squaredNorm() : 0.0;
    double e = 0.0;  // depression beyond what the optical axis can take
    if (w_r_ > 0) {
      const double dep = std::asin(std::clamp(se, -1.0, 1.0));
      e = dep < pitch_lo_ ? pitch_lo_ - dep : dep > pitch_hi_ ? dep - pitch_hi_ : 0.0;
    }
    c.framing = w_r_ * e * e;
    return CandidateReject::kNone;
  }

  /// The point is on the coarse lattice (even world indices).
  bool onCoarse(int i, int j, int k) const {
    return ((lat_.lo[0] + i) & 1) == 0 && ((lat_.lo[1] + j) & 1) == 0 &&
           ((lat_.lo[2] + k) & 1) == 0;
  }

  const Eigen::Vector3d* previousAt(int k) const {
    return k - 1 < static_cast<int>(previous_.size()) && previous_[k - 1] ? &*previous_[k - 1]
                                                                          : nullptr;
  }

  /// Lattice box (local indices, clamped) of the points within `radius` of `c`.
  void latticeRange(const Eigen::Vector3d& c, double radius, int lo[3], int hi[3]) const {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, static_cast<int>(std::ceil((c[a] - radius) / lat_.h)) - lat_.lo[a]);
      hi[a] = std::min(lat_.n[a] - 1,
                       static_cast<int>(std::floor((c[a] + radius) / lat_.h)) - lat_.lo[a]);
    }
  }

  /// Candidates V_k. With a finite incumbent (search = bounded) a point whose proven lower
  /// bound of any path through it exceeds the incumbent's cost is skipped (pruned_nodes), and
  /// the scan covers only the region where such a bound can hold.
  void buildCandidates(int k) {
    const Eigen::Vector3d& t = targets_[k];
    LayerNodes& L = layers_[k];
    PreplanLayerStats& st = stats_[k - 1];
    const bool filter = bounded_ && std::isfinite(upper_);
    double du = lv_.d_u, dl = lv_.d_l;
    if (filter && o_.w_d > 0) {
      // The tracking term alone must stay below the incumbent's cost.
      du = std::min(du, o_.d_des + std::sqrt(upper_ / o_.w_d));
      dl = std::max(dl, o_.d_des - std::sqrt(upper_ / o_.w_d));
    }
    const double dl2 = lv_.d_l * lv_.d_l, du2 = du * du, inner2 = dl * dl;
    int rlo[3], rhi[3];
    latticeRange(t, du, rlo, rhi);
    const Eigen::Vector3d* prev = previousAt(k);
    if (filter && prev && w_c_ > 0) {
      int plo[3], phi[3];
      latticeRange(*prev, std::sqrt(upper_ / w_c_), plo, phi);
      for (int a = 0; a < 3; ++a)
        rlo[a] = std::max(rlo[a], plo[a]), rhi[a] = std::min(rhi[a], phi[a]);
    }
    // search = bounded: a point farther than k d_max from v_0 is on no path (each edge is at
    // most d_max long), so the scan covers only the ball of that radius around v_0; those
    // points are left untested (the exhaustive search and the full graph list every candidate).
    const bool reach_cut = bounded_ && o_.prune_by_bounds;
    const double reach = k * o_.d_max * (1 + 1e-9), reach2 = reach * reach;
    if (reach_cut) {
      int vlo[3], vhi[3];
      latticeRange(v0_, reach, vlo, vhi);
      for (int a = 0; a < 3; ++a)
        rlo[a] = std::max(rlo[a], vlo[a]), rhi[a] = std::min(rhi[a], vhi[a]);
    }
    const double h = lat_.h;
    // Rows outside [min_altitude, max_altitude] hold no candidate (candidateAt rejects them):
    // they are not scanned (one row of margin each way, which candidateAt decides).
    rlo[2] = std::max(rlo[2], static_cast<int>(std::ceil(o_.min_altitude / h)) - 1 - lat_.lo[2]);
    rhi[2] = std::min(rhi[2], static_cast<int>(std::floor(o_.max_altitude / h)) + 1 - lat_.lo[2]);
    // Lattice x range [ilo, ihi] of the row (y, z) inside the ball of radius^2 r2 around c,
    // within [ilo, ihi]; false: the row misses the ball.
    auto rowInBall = [&](const Eigen::Vector3d& c, double r2, double y, double z, int& ilo,
                         int& ihi) {
      const double rest = r2 - sq(y - c.y()) - sq(z - c.z());
      if (rest < 0) return false;
      const double half = std::sqrt(rest);
      ilo = std::max(ilo, static_cast<int>(std::ceil((c.x() - half) / h - 1e-9)) - lat_.lo[0]);
      ihi = std::min(ihi, static_cast<int>(std::floor((c.x() + half) / h + 1e-9)) - lat_.lo[0]);
      return true;
    };
    // search = bounded: the line-of-sight elevation asin(dz / d) of a row at height dz above
    // the aim point is in [elev_lo, elev_hi] only for dz / sin(elev_hi) <= d <= dz / sin(elev_lo)
    // (both sines > 0), so the row is cut to that shell too (a relative margin leaves the
    // boundary points to candidateAt); the points cut are left untested.
    const double s_lo = sin_elev_lo_, s_hi = sin_elev_hi_;
    const bool elevation_cut = reach_cut && s_lo > 0 && s_hi > 0;
    for (int kk = rlo[2]; kk <= rhi[2]; ++kk)
      for (int jj = rlo[1]; jj <= rhi[1]; ++jj) {
        // x range of the row inside the ball of radius du (an empty row is skipped).
        const double y = h * (lat_.lo[1] + jj), z = h * (lat_.lo[2] + kk);
        const double dy = y - t.y(), dz = z - t.z();
        int ilo = rlo[0], ihi = rhi[0];
        double outer2 = du2, inner_r2 = dl > lv_.d_l ? inner2 : 0.0;
        if (elevation_cut) {
          if (!(dz > 0)) continue;  // no point of the row is above the aim point
          outer2 = std::min(outer2, sq(dz / s_lo) * (1 + 1e-9));
          inner_r2 = std::max(inner_r2, sq(dz / s_hi) * (1 - 1e-9));
        }
        if (!rowInBall(t, outer2, y, z, ilo, ihi)) continue;
        if (reach_cut && !rowInBall(v0_, reach2, y, z, ilo, ihi)) continue;
        // Points strictly inside the inner ball (radius dl, or the elevation's) are skipped as
        // a block.
        const double inner = inner_r2 - dy * dy - dz * dz;
        int skip_lo = ihi + 1, skip_hi = ihi;
        if (inner > 0) {
          const double w = std::sqrt(inner);
          skip_lo = std::max(ilo, static_cast<int>(std::floor((t.x() - w) / h)) + 1 - lat_.lo[0]);
          skip_hi = std::min(ihi, static_cast<int>(std::ceil((t.x() + w) / h)) - 1 - lat_.lo[0]);
        }
        if (budget_ && budget_->exhausted()) return;
        for (int ii = ilo; ii <= ihi; ++ii) {
          if (ii == skip_lo && skip_hi >= skip_lo) {
            ii = skip_hi;  // untested: not counted as shell points
            continue;
          }
          if (stride_ > 1 && !onCoarse(ii, jj, kk)) continue;
          const Eigen::Vector3d p = lat_.point(ii, jj, kk);
          const double d2 = (p - t).squaredNorm();
          if (d2 < dl2 || d2 > du2) continue;
          ++st.shell_points;
          if (budget_) budget_->spend();
          const double d = std::sqrt(d2);
          double togo = 0.0;  // toGo(k, p), computed here when filtering
          if (filter) {
            // Lower bound of every path through p without its framing term (>= 0).
            double node = o_.w_d * sq(d - o_.d_des);
            if (prev) node += w_c_ * (p - *prev).squaredNorm();
            togo = toGo(k, p);
            if (beyondUpper(fromStart(k, p) + node + togo)) {
              ++st.pruned_candidates;
              continue;
            }
          }
          CandidateTerms c;
          const CandidateReject why = candidateAt(k, p, d, c);
          if (why == CandidateReject::kElevation) {
            ++st.rejected_elevation;
            continue;
          }
          if (why == CandidateReject::kBounds) {
            ++st.rejected_bounds;
            continue;
          }
          if (why == CandidateReject::kClearance) {
            ++st.rejected_clearance;
            continue;
          }
          const std::size_t idx = lat_.index(ii, jj, kk);
          // With pruning, psi is checked when the node is first needed (ensureVisible);
          // nodes proven irrelevant before that never cost a visibility() call.
          double psi = kNaN;
          signed char state = 0;
          if (!o_.prune_by_bounds) {
            psi = rawPsi(k, idx, ii, jj, kk);
            if (!(psi > lv_.threshold)) {
              ++st.rejected_visibility;
              continue;
            }
            state = 1;
          }
          L.vis_state.push_back(state);
          L.pos.push_back(p);
          L.cell.push_back({ii, jj, kk});
          L.idx.push_back(idx);
          L.phi.push_back(c.phi);
          L.psi.push_back(psi);
          L.tracking.push_back(c.tracking);
          L.consistency.push_back(c.consistency);
          L.framing.push_back(c.framing);
          L.node.push_back(c.node());
          L.togo.push_back(filter ? togo : bounded_ ? toGo(k, p) : 0.0);
          L.best.push_back(kInf);
          L.pred.push_back(-1);
        }
      }
    st.nodes = L.size();
  }

  /// Why layer k has no candidate.
  std::string emptyLayer(int k) const {
    std::string why = "V_" + std::to_string(k) + " is empty";
    if (bounded_ && o_.prune_by_bounds) why += " within " + std::to_string(k) + " d_max of v_0";
    return why;
  }

  /// Checks (once) that node j of layer k sees its target: psi > threshold.
  bool ensureVisible(int k, int j) {
    LayerNodes& L = layers_[k];
    if (L.vis_state[j] == 0) {
      const auto& c = L.cell[j];
      L.psi[j] = rawPsi(k, L.idx[j], c[0], c[1], c[2]);
      L.vis_state[j] = L.psi[j] > lv_.threshold ? 1 : -1;
    }
    return L.vis_state[j] > 0;
  }

  /// Final node counts once the lazy visibility checks are done.
  void finishStats() {
    for (int k = 1; k <= N_; ++k) {
      PreplanLayerStats& st = stats_[k - 1];
      const LayerNodes& L = layers_[k];
      for (signed char v : L.vis_state) {
        if (v < 0) ++st.rejected_visibility, --st.nodes;
        if (v == 0) ++st.unchecked_visibility;
      }
    }
  }

  // ---------------------------------------------------------------- edge costs
  /// Interval and visibility terms from the two psi integrals (or means) of an edge.
  bool combine(double len, double I1, double I2, PreplanEdge& e) const {
    e.interval = paper_ ? len * len : len;
    if (w_v_ == 0.0) {
      e.visibility = 0.0;
      return true;
    }
    double a = I1, b = I2;
    if (mean_psi_ && len > 0) a /= len, b /= len;
    if (!(a > 0.0) || !(b > 0.0)) return false;
    e.visibility = w_v_ / std::sqrt(a * b);
    return true;
  }

  /// Psi integrals over a general segment on the lattice field (pieces + exact cubic integral).
  void fieldIntegrals(int m1, int m2, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      double& I1, double& I2) {
    const double len = (b - a).norm();
    I1 = I2 = 0.0;
    if (mean_psi_ && len == 0.0) {
      // The reference variant's mean at a point is the field value there.
      len0Means(m1, m2, a, I1, I2);
      return;
    }
    detail::forEachTrilinearPiece(geom_, a, b, breaks_, [&](const detail::TrilinearPiece& p) {
      double v[8];
      for (int pass = 0; pass < 2; ++pass) {
        const int m = pass == 0 ? m1 : m2;
        detail::pieceCorners(
            p, [&](int i, int j, int k) { return fieldPsi(m, lat_.index(i, j, k)); }, v);
        const double I = len * detail::cubicIntegral(detail::pieceCubic(p, v), p.s1 - p.s0);
        (pass == 0 ? I1 : I2) += I;
      }
    });
  }

  void len0Means(int m1, int m2, const Eigen::Vector3d& a, double& I1, double& I2) {
    detail::forEachTrilinearPiece(geom_, a, a, breaks_, [&](const detail::TrilinearPiece& p) {
      double v[8];
      for (int pass = 0; pass < 2; ++pass) {
        const int m = pass == 0 ? m1 : m2;
        detail::pieceCorners(
            p, [&](int i, int j, int k) { return fieldPsi(m, lat_.index(i, j, k)); }, v);
        (pass == 0 ? I1 : I2) = detail::pieceCubic(p, v)[0];
      }
    });
  }

  /// Psi integrals by Gauss-Legendre quadrature of the exact psi.
  void exactIntegrals(int m1, int m2, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      double& I1, double& I2) {
    const double len = (b - a).norm();
    I1 = I2 = 0.0;
    if (mean_psi_ && len == 0.0) {
      I1 = exactPsi(m1, a);
      I2 = exactPsi(m2, a);
      return;
    }
    for (std::size_t q = 0; q < gl_x_.size(); ++q) {
      const Eigen::Vector3d x = a + gl_x_[q] * (b - a);
      I1 += len * gl_w_[q] * exactPsi(m1, x);
      I2 += len * gl_w_[q] * exactPsi(m2, x);
    }
  }

  /// The weights of offset (dx, dy, dz) with their linear offsets on the current lattice.
  const GeometricStencil& stencil(int dx, int dy, int dz) {
    GeometricStencil& s = geometricStencil(dx, dy, dz);
    if (s.linear_n[0] != lat_.n[0] || s.linear_n[1] != lat_.n[1]) {
      s.linear.clear();
      for (const auto& o : s.offset)
        s.linear.push_back(o[0] + static_cast<std::int64_t>(lat_.n[0]) *
                                      (o[1] + static_cast<std::int64_t>(lat_.n[1]) * o[2]));
      s.linear_n[0] = lat_.n[0];
      s.linear_n[1] = lat_.n[1];
    }
    return s;
  }

  /// The weights of offset (dx, dy, dz) from the thread's stencil cache (built once).
  GeometricStencil& geometricStencil(int dx, int dy, int dz) {
    const int R = stencil_radius_;
    GeometricStencil& s = stencilCache(lat_.h, R).at(dx, dy, dz);
    if (s.built) return s;
    s.built = true;
    // Virtual lattice with the tail at cell (R, R, R); unit spacing (weights scale with h).
    GridGeometry g;
    g.resolution = 1.0;
    g.min = {-R - 0.5, -R - 0.5, -R - 0.5};
    g.nx = g.ny = g.nz = 2 * R + 1;
    const Eigen::Vector3d d(dx, dy, dz);
    const double len = lat_.h * d.norm();
    std::map<std::array<int, 3>, double> acc;
    detail::forEachTrilinearPiece(
        g, Eigen::Vector3d::Zero(), d, breaks_, [&](const detail::TrilinearPiece& p) {
          for (int c = 0; c < 8; ++c) {
            double v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
            v[c] = 1.0;
            const double w = len * detail::cubicIntegral(detail::pieceCubic(p, v), p.s1 - p.s0);
            if (w == 0.0) continue;
            // Keyed (z, y, x): the order of the linear offsets, in which they are summed.
            acc[{((c & 4) ? p.i1[2] : p.i0[2]) - R, ((c & 2) ? p.i1[1] : p.i0[1]) - R,
                 ((c & 1) ? p.i1[0] : p.i0[0]) - R}] += w;
          }
        });
    for (const auto& [off, w] : acc) {
      s.offset.push_back({off[2], off[1], off[0]});
      s.weight.push_back(w);
    }
    return s;
  }

  /// Interval and visibility terms of segment a -> b from layer k-1 to layer k; `ca` (with
  /// its lattice index ia) when a is a lattice point, as b always is when ca is given.
  /// False: c_v infinite.
  bool segmentTerms(int k, const Eigen::Vector3d& a, const std::array<int, 3>* ca, std::size_t ia,
                    const Eigen::Vector3d& b, const std::array<int, 3>& cb, PreplanEdge& e) {
    const double len = (b - a).norm();
    double I1, I2;
    if (exact_psi_) {
      exactIntegrals(k - 1, k, a, b, I1, I2);
    } else if (!ca) {
      fieldIntegrals(k - 1, k, a, b, I1, I2);
    } else if (mean_psi_ && len == 0.0) {
      I1 = fieldPsi(k - 1, ia);
      I2 = fieldPsi(k, ia);
    } else {
      const GeometricStencil& s = stencil(cb[0] - (*ca)[0], cb[1] - (*ca)[1], cb[2] - (*ca)[2]);
      I1 = I2 = 0.0;
      const std::int64_t base = static_cast<std::int64_t>(ia);
      const std::size_t n = s.linear.size();
      // One pass: each lattice psi (evaluated when missing) enters the sums at once, the same
      // terms in the same order as fieldPsi's.
      const float* psi1 = psi_cache_.values[k - 1].data();
      const float* psi2 = psi_cache_.values[k].data();
      const double floor = lv_.psi_floor;
      const std::int64_t* off = s.linear.data();
      const double* w = s.weight.data();
      for (std::size_t q = 0; q < n; ++q) {
        const std::size_t idx = static_cast<std::size_t>(base + off[q]);
        const float p1 = psi1[idx], p2 = psi2[idx];
        const double va = std::isnan(p1) ? rawPsi(k - 1, idx) : static_cast<double>(p1);
        const double vb = std::isnan(p2) ? rawPsi(k, idx) : static_cast<double>(p2);
        I1 += w[q] * std::max(va, floor);
        I2 += w[q] * std::max(vb, floor);
      }
    }
    return combine(len, I1, I2, e);
  }

  /// Exact terms of edge (node i of layer k-1) -> (node j of layer k), k >= 2; false: c_v infinite.
  bool latticeEdge(int k, int i, int j, PreplanEdge& e) {
    const LayerNodes& P = layers_[k - 1];
    const LayerNodes& L = layers_[k];
    if (!segmentTerms(k, P.pos[i], &P.cell[i], P.idx[i], L.pos[j], L.cell[j], e)) return false;
    headTerms(k, P.pos[i], L.pos[j], termsOf(L, j), P.psi[i], L.psi[j], e);
    return true;
  }

  /// The candidate terms of node j of a layer.
  static CandidateTerms termsOf(const LayerNodes& L, int j) {
    return {L.phi[j], L.tracking[j], L.consistency[j], L.framing[j]};
  }

  /// Completes edge a -> b into layer k, whose interval and visibility terms are set: the head
  /// node's terms (tracking, consistency, framing), the motion term, and the cost. Every edge
  /// (lattice, source, the dive's) is completed here, so that all of them cost the same.
  /// psi_a, psi_b: psi of a for x^_{p,k-1} and of b for x^_{p,k} (the motion gate).
  void headTerms(int k, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const CandidateTerms& c,
                 double psi_a, double psi_b, PreplanEdge& e) const {
    e.tracking = c.tracking;
    e.consistency = c.consistency;
    e.framing = c.framing;
    e.cost = e.interval + e.visibility + c.node();
    e.motion = 0;
    motionTerm(k, a, b, psi_a, psi_b, e);
    travelTerm(k, a, b, e);
  }

  /// Largest angle [rad] between two of the target's steps: the forecast's x^_{p,k} -
  /// x^_{p,k-1} (the target's start to x^_{p,1} included) and, when given, the observed one
  /// from target_past to the start (steps shorter than 1 mm left out): how far the target turns
  /// from its recent past to the end of the horizon.
  double forecastTurn() const {
    std::vector<Eigen::Vector3d> steps;
    if (in_.target_past) {
      const Eigen::Vector3d s = targets_.front() - eig(*in_.target_past);
      if (s.norm() > 1e-3) steps.push_back(s.normalized());
    }
    for (std::size_t k = 1; k < targets_.size(); ++k) {
      const Eigen::Vector3d s = targets_[k] - targets_[k - 1];
      if (s.norm() > 1e-3) steps.push_back(s.normalized());
    }
    double turn = 0.0;
    for (std::size_t i = 0; i < steps.size(); ++i)
      for (std::size_t j = i + 1; j < steps.size(); ++j)
        turn = std::max(turn, std::acos(std::clamp(steps[i].dot(steps[j]), -1.0, 1.0)));
    return turn;
  }

  /// Footage travel term of edge (a at t_{k-1}) -> (b at t_k), only when the target turns by
  /// travel_turn or more (forecastTurn): w_travel max(0, ||b - a|| - (1 + travel_slack) ||x^_{p,k}
  /// - x^_{p,k-1}||), the metres the chaser flies beyond the target's own step (a swing round the
  /// outside of the turn pays, cutting inside it does not; non-negative, so the search's lower
  /// bounds still hold). Booked with the motion term.
  void travelTerm(int k, const Eigen::Vector3d& a, const Eigen::Vector3d& b, PreplanEdge& e) const {
    if (!(w_t_ > 0)) return;
    const double excess =
        (b - a).norm() - (1.0 + o_.travel_slack) * (targets_[k] - targets_[k - 1]).norm();
    if (!(excess > 0)) return;
    e.motion += w_t_ * excess;
    e.cost += w_t_ * excess;
  }

  /// Footage motion term of edge (a at t_{k-1}) -> (b at t_k): the chaser's step relative to
  /// the aim point's, r = (b - a) - (x^_{p,k} - x^_{p,k-1}), w_m w_v ||r||^2 (motion_norm =
  /// length: w_m w_v ||r||); with motion = lateral only its part across the line of sight at the
  /// edge's middle; with motion_gate g,
  /// times max(0, 1 - (psi_b - psi_a) / g), so that a step that buys psi pays less
  /// (non-negative in every case: the search's lower bounds still hold).
  void motionTerm(int k, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double psi_a,
                  double psi_b, PreplanEdge& e) const {
    if (!(w_m_ > 0)) return;
    double gate = 1.0;
    if (o_.motion_gate > 0 && std::isfinite(psi_a) && std::isfinite(psi_b))
      gate = std::clamp(1.0 - (psi_b - psi_a) / o_.motion_gate, 0.0, 1.0);
    if (gate == 0.0) return;
    Eigen::Vector3d r = (b - a) - (targets_[k] - targets_[k - 1]);
    if (o_.motion == PreplanOptions::MotionTerm::kLateral) {
      const Eigen::Vector3d los = (a + b) - (targets_[k] + targets_[k - 1]);
      if (los.squaredNorm() > 0) r -= r.dot(los) / los.squaredNorm() * los;
    }
    const double size =
        o_.motion_norm == PreplanOptions::MotionNorm::kLength ? r.norm() : r.squaredNorm();
    e.motion = gate * w_m_ * size;
    e.cost += e.motion;
  }

  /// Framing window of edge (a at t_{k-1}) -> (b at t_k) against the forecast aim points:
  /// at every sample the aim point's depression stays in the camera's window and its distance
  /// at least d_l (chaser and target both move linearly along the edge). A source edge whose
  /// start breaks the window (recovering) is checked on its second half only.
  bool edgeFramed(int k, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    if (!framed_ || !lv_.edge_framing) return true;
    const Eigen::Vector3d r0 = a - targets_[k - 1], r1 = b - targets_[k];
    auto inside = [&](const Eigen::Vector3d& r) {
      const double d = r.norm();
      if (d < lv_.d_l) return false;
      return inDepressionWindow(std::clamp(r.z() / d, -1.0, 1.0));
    };
    const int first = k == 1 && !inside(r0) ? kFramingSamples / 2 : 1;
    for (int i = first; i < kFramingSamples; ++i) {
      const double s = static_cast<double>(i) / kFramingSamples;
      if (!inside(r0 + s * (r1 - r0))) return false;
    }
    return true;
  }

  /// asin(x) in [dep_lo_, dep_hi_], decided on x against the window's sines (asin is
  /// increasing) and by asin itself only within 1e-12 of a bound, where the two could round
  /// differently: the same decisions as comparing asin(x), without an asin per sample.
  bool inDepressionWindow(double x) const {
    if (x < sin_dep_lo_ - kSineMargin) return false;
    if (x > sin_dep_hi_ + kSineMargin) return false;
    if (x > sin_dep_lo_ + kSineMargin && x < sin_dep_hi_ - kSineMargin) return true;
    const double dep = std::asin(x);
    return dep >= dep_lo_ && dep <= dep_hi_;
  }

  bool sourceEdge(int j, PreplanEdge& e) {
    const LayerNodes& L = layers_[1];
    if (!segmentTerms(1, v0_, nullptr, 0, L.pos[j], L.cell[j], e)) return false;
    headTerms(1, v0_, L.pos[j], termsOf(L, j), psi0_, L.psi[j], e);
    return true;
  }

  PreplanEdge edgeFromSource(int j) {
    PreplanEdge e;
    sourceEdge(j, e);
    return e;
  }
  PreplanEdge edgeBetween(int k, int i, int j) {
    PreplanEdge e;
    latticeEdge(k, i, j, e);
    return e;
  }

  bool clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double phi_a, double phi_b) {
    return segmentIsClear(*col_, a, b, o_.r_safe, phi_a, phi_b, &clear_stats_);
  }

  /// Lower bound of interval + w_v c_v over edges of length len between layers k-1 and k.
  double costLowerBound(int k, double len) const {
    const double interval = paper_ ? len * len : len;
    if (w_v_ == 0.0) return interval;
    const double P = psi_product_[k];
    if (!(P > 0.0)) return kInf;  // every psi <= 0: c_v infinite
    if (!std::isfinite(P)) return interval;
    if (!mean_psi_) return len > 0 ? interval + w_v_ / (len * psi_root_[k]) : kInf;
    return interval + mean_bound_[k];
  }

  /// The level's factors of costLowerBound per layer k: the product P of the psi bounds at
  /// x^_{p,k-1} and x^_{p,k} (floored), sqrt(P), and w_v / sqrt(P) (the means' c_v bound).
  void prepareEdgeBounds() {
    psi_product_.assign(N_ + 1, 0.0);
    psi_root_.assign(N_ + 1, 0.0);
    mean_bound_.assign(N_ + 1, 0.0);
    for (int k = 1; k <= N_; ++k) {
      const double P =
          std::max(psi_bound_[k - 1], lv_.psi_floor) * std::max(psi_bound_[k], lv_.psi_floor);
      psi_product_[k] = P;
      psi_root_[k] = std::sqrt(P);
      mean_bound_[k] = w_v_ / psi_root_[k];
    }
  }

  /// Smallest costLowerBound(k, len) over 0 < len <= d_max (any edge into layer k).
  double edgeBoundMin(int k) const {
    if (w_v_ == 0.0) return 0.0;
    const double P = psi_product_[k];
    if (!(P > 0.0)) return kInf;
    if (!std::isfinite(P)) return 0.0;
    if (mean_psi_) return mean_bound_[k];
    // len^2 + w_v / (len sqrt(P)) is convex with its minimum at cbrt(w_v / (2 sqrt(P))).
    return costLowerBound(k, std::min(o_.d_max, std::cbrt(w_v_ / (2.0 * psi_root_[k]))));
  }

  /// Lower bound of the node terms of layer m for a node within `reach` of x (triangle
  /// inequality on the tracking distance and on the distance to the previous plan).
  double nodeBound(int m, const Eigen::Vector3d& x, double reach) const {
    const double dev = std::abs((x - targets_[m]).norm() - o_.d_des) - reach;
    double lb = dev > 0 ? o_.w_d * dev * dev : 0.0;
    if (const Eigen::Vector3d* prev = previousAt(m); prev && w_c_ > 0) {
      const double r = (x - *prev).norm() - reach;
      if (r > 0) lb += w_c_ * r * r;
    }
    return lb;
  }

  /// Admissible and consistent lower bound of the cost from x (a node of layer k) to the end.
  double toGo(int k, const Eigen::Vector3d& x) const {
    double lb = 0.0;
    for (int m = k + 1; m <= N_; ++m) lb += edge_min_[m] + nodeBound(m, x, (m - k) * o_.d_max);
    return lb;
  }

  /// Lower bound of the cost from v_0 to x (a node of layer k) without x's own node terms:
  /// its k edges (each at least edgeBoundMin; together at least |x - v_0|^2 / k, or |x - v_0|
  /// unsquared) and the node terms of layers 1..k-1.
  double fromStart(int k, const Eigen::Vector3d& x) const {
    double edges = 0.0;
    for (int m = 1; m <= k; ++m) edges += edge_min_[m];
    const double dist = (x - v0_).norm();
    edges = std::max(edges, paper_ ? dist * dist / k : dist);
    for (int m = 1; m < k; ++m) edges += nodeBound(m, x, (k - m) * o_.d_max);
    return edges;
  }

  // ---------------------------------------------------------------- greedy dive
  /// A feasible path by a greedy descent: at each layer the lattice points within d_max are
  /// ranked by their proven bound (path so far + edge bound + node terms + toGo), the best
  /// ranked are evaluated exactly (visibility, framing, cost, clearance) until the bound of the
  /// next one cannot beat the best found, and the best (cost so far + toGo) is taken. Its cost
  /// is the incumbent upper_ (infinity when it gets stuck or the budget runs out).
  /// With `follow`, a layer whose time the previous plan covers (PreplanInput::previous) takes
  /// only the 8 lattice points around the previous plan's position there: the previous plan
  /// shifted in time, costed exactly under the current input. A layer without any feasible
  /// step sends the dive back to the latest layer with another evaluated step (the next in
  /// cost so far + toGo, its clearance checked when taken), at most kDiveExpansions layer
  /// scans in all. Returns the path's cost (inf and an empty path when stuck or the budget ran
  /// out).
  double dive(bool follow, std::vector<DiveStep>& out) {
    out.clear();
    std::vector<std::vector<DiveOption>> alts(N_ + 1);  // per layer, ascending total
    std::vector<std::size_t> pick(N_ + 1, 0);
    std::vector<DiveStep> path;
    std::vector<double> cost(N_ + 1, 0.0);  // cost so far at each layer of the path
    const double phi0 = phiAt(*col_, v0_);
    int expansions = 0;
    for (int k = 1; k <= N_;) {
      const DiveStep* at = path.empty() ? nullptr : &path.back();
      const Eigen::Vector3d x = at ? at->pos : v0_;
      if (!diveLayer(follow, k, x, at, cost[k - 1], alts[k])) return kInf;
      ++expansions;
      pick[k] = 0;
      // The first alternative whose edge keeps the clearance (the best one is checked).
      auto take = [&](int m) {
        const DiveStep* from = m >= 2 ? &path[m - 2] : nullptr;
        for (; pick[m] < alts[m].size(); ++pick[m]) {
          DiveOption& a = alts[m][pick[m]];
          if (a.clearance == 0)
            a.clearance =
                clear(from ? from->pos : v0_, a.step.pos, from ? from->phi : phi0, a.step.phi) ? 1
                                                                                               : -1;
          if (a.clearance > 0) return true;
        }
        return false;
      };
      while (!take(k)) {
        // Stuck at layer k: back to the latest layer with an untried alternative.
        if (k == 1 || expansions >= kDiveExpansions) return kInf;
        --k;
        path.pop_back();
        ++pick[k];
        ++backtracks_;
      }
      path.push_back(alts[k][pick[k]].step);
      cost[k] = cost[k - 1] + path.back().edge.cost;
      ++k;
    }
    out = std::move(path);
    return cost[N_];
  }

  /// One layer of the dive from x (the step `at` of layer k-1, none at v_0) with cost so far
  /// g: the evaluated steps of layer k with a finite cost, ascending in g + cost + toGo; the
  /// first is the best and its clearance is checked, the others' only when taken. False when
  /// the budget ran out.
  bool diveLayer(bool follow, int k, const Eigen::Vector3d& x, const DiveStep* at, double g,
                 std::vector<DiveOption>& alts) {
    alts.clear();
    using Option = DiveRank;
    std::vector<Option>& options = dive_options_;
    options.clear();
    const double phi_x = at ? at->phi : phiAt(*col_, v0_);
    const double d2max = o_.d_max * o_.d_max * (1 + 1e-12);
    const auto by_key = [](const Option& a, const Option& b) { return a.key < b.key; };
    const Eigen::Vector3d& t = targets_[k];
    const Eigen::Vector3d* prev = previousAt(k);
    const double dl2 = lv_.d_l * lv_.d_l, du2 = lv_.d_u * lv_.d_u;
    const double s_lo = sin_elev_lo_, s_hi = sin_elev_hi_;
    int lo[3], hi[3];
    latticeRange(x, o_.d_max, lo, hi);
    if (follow && k - 1 < static_cast<int>(follow_.size()) && follow_[k - 1]) {
      for (int a = 0; a < 3; ++a) {
        const int c = static_cast<int>(std::floor((*follow_[k - 1])[a] / lat_.h)) - lat_.lo[a];
        lo[a] = std::max(lo[a], c), hi[a] = std::min(hi[a], c + 1);
      }
    }
    for (int kk = lo[2]; kk <= hi[2]; ++kk)
      for (int jj = lo[1]; jj <= hi[1]; ++jj) {
        if (budget_ && budget_->exhausted()) return false;
        for (int ii = lo[0]; ii <= hi[0]; ++ii) {
          const Eigen::Vector3d p = lat_.point(ii, jj, kk);
          const double len2 = (p - x).squaredNorm();
          const double d2 = (p - t).squaredNorm();
          if (len2 > d2max || d2 < dl2 || d2 > du2) continue;
          const double d = std::sqrt(d2);
          // Outside the elevation window or the altitude bounds: candidateAt would reject it
          // (not ranked, not spent).
          const double se = (p.z() - t.z()) / d;
          if (se < s_lo || se > s_hi || p.z() < o_.min_altitude || p.z() > o_.max_altitude)
            continue;
          if (budget_) budget_->spend();
          const double lb = costLowerBound(k, std::sqrt(len2));
          if (!std::isfinite(lb)) continue;
          double node = o_.w_d * sq(d - o_.d_des);
          if (prev) node += w_c_ * (p - *prev).squaredNorm();
          options.push_back({g + lb + node + toGo(k, p), {ii, jj, kk}, d});
        }
      }
    // Best bounds first, sorted in growing chunks: the first few usually decide.
    std::size_t sorted = 0;
    double best = kInf;
    int evaluated = 0;
    for (std::size_t q = 0; q < options.size(); ++q) {
      if (q >= sorted) {
        const std::size_t n = std::min(options.size(), std::max<std::size_t>(64, 2 * sorted));
        std::nth_element(options.begin() + sorted, options.begin() + (n - 1), options.end(),
                         by_key);
        std::sort(options.begin() + sorted, options.begin() + n, by_key);
        sorted = n;
      }
      const Option& opt = options[q];
      if (opt.key >= best || (std::isfinite(best) && evaluated >= kDiveEvaluations)) break;
      if (budget_ && budget_->exhausted()) return false;
      DiveStep step;
      step.pos = lat_.point(opt.cell[0], opt.cell[1], opt.cell[2]);
      step.cell = {opt.cell[0], opt.cell[1], opt.cell[2]};
      step.idx = lat_.index(opt.cell[0], opt.cell[1], opt.cell[2]);
      CandidateTerms c;
      if (candidateAt(k, step.pos, opt.d, c) != CandidateReject::kNone) continue;
      step.phi = c.phi;
      step.psi = rawPsi(k, step.idx, opt.cell[0], opt.cell[1], opt.cell[2]);
      if (!(step.psi > lv_.threshold)) continue;
      ++evaluated;
      if (budget_) budget_->spend();
      if (!edgeFramed(k, x, step.pos)) continue;
      PreplanEdge& e = step.edge;
      if (!segmentTerms(k, x, at ? &at->cell : nullptr, at ? at->idx : 0, step.pos, step.cell, e))
        continue;
      headTerms(k, x, step.pos, c, at ? at->psi : psi0_, step.psi, e);
      const double total = g + e.cost + toGo(k, step.pos);
      if (!(total < best)) {
        alts.push_back({step, total, 0});  // a fallback; its clearance is checked if taken
        continue;
      }
      if (!clear(x, step.pos, phi_x, step.phi)) continue;
      best = total;
      alts.push_back({step, total, 1});
    }
    // Ascending total: the best (checked) first; stable, so the order is reproducible.
    std::stable_sort(alts.begin(), alts.end(),
                     [](const DiveOption& a, const DiveOption& b) { return a.total < b.total; });
    return true;
  }

  /// The incumbent: the cheaper of the greedy dive and (with a previous plan) the previous
  /// plan followed by the same dive.
  void incumbentDives() {
    dive_.clear();
    upper_ = dive(false, dive_);
    if (std::none_of(follow_.begin(), follow_.end(), [](const auto& q) { return q.has_value(); }))
      return;
    std::vector<DiveStep> path;
    const double cost = dive(true, path);
    ++follow_dives_;
    if (cost < upper_) {
      upper_ = cost;
      dive_ = std::move(path);
      ++follow_wins_;
    }
  }

  /// The same bounded DP on the coarse lattice (every second point, the fine edge costs): its
  /// optimum is a feasible path of the fine lattice, and replaces the dive's path as the
  /// incumbent when cheaper. Its statistics are not kept.
  void coarsePass() {
    stride_ = 2;
    bool ok = true;
    for (int k = 1; k <= N_ && ok; ++k) {
      buildCandidates(k);
      ok = !exhausted() && layers_[k].size() > 0;
    }
    if (ok) firstLayer();
    ok = ok && !exhausted();
    if (ok) computeCostToGo();
    for (int k = 2; k <= N_ && ok; ++k) ok = connectLayer(k, false);
    if (ok) {
      const LayerNodes& last = layers_[N_];
      int best = -1;
      for (std::size_t j = 0; j < last.size(); ++j)
        if (std::isfinite(last.best[j]) && (best < 0 || last.best[j] < last.best[best]))
          best = static_cast<int>(j);
      if (best >= 0 && last.best[best] < upper_) {
        std::vector<int> chain(N_ + 1, -1);
        chain[N_] = best;
        for (int k = N_; k >= 2; --k) chain[k - 1] = layers_[k].pred[chain[k]];
        dive_ = pathOf(chain);
        upper_ = last.best[best];
      }
    }
    stride_ = 1;
    resetLayers();
    stats_.assign(N_, PreplanLayerStats{});
    kept_.clear();
  }

  /// Feasibility of the level without costs, for a level whose dive found no path: the same
  /// forward pass as the DP over every candidate, but a node is reachable as soon as one tail
  /// gives it a feasible edge (every hard constraint of the level: psi of the node, framing
  /// window, finite c_v, clearance), the tails' framing window tested before the node's psi,
  /// then in ascending (best cost so far + edge bound) until the first feasible edge. False
  /// (with `why`) when a layer has no reachable node: the level has no path, proven, and no
  /// costed search is needed. Otherwise true, and the path it found, whose edges are costed
  /// exactly, is the incumbent (when the budget ran out first: true, no incumbent). Its
  /// candidates, statistics and edges are not kept when it finds a path.
  bool feasibilityPass(std::string& why) {
    feasibility_ = true;
    bool decided = false;  // some layer has no reachable node
    for (int k = 1; k <= N_ && !exhausted(); ++k) {
      buildCandidates(k);
      if (exhausted()) break;  // a scan cut short proves nothing
      if (layers_[k].size() == 0) {
        why = emptyLayer(k);
        decided = true;
        break;
      }
    }
    if (!decided && !exhausted()) firstLayer();
    for (int k = 1; k <= N_ && !decided && !exhausted(); ++k) {
      if (k >= 2 && !connectLayer(k, false)) break;
      const std::vector<double>& best = layers_[k].best;
      if (std::none_of(best.begin(), best.end(), [](double b) { return std::isfinite(b); })) {
        why = "no path through the layered graph (V_" + std::to_string(k) + " is unreachable)";
        decided = true;
      }
    }
    feasibility_ = false;
    if (decided) return false;
    const LayerNodes& last = layers_[N_];
    if (!exhausted()) {
      const int best = static_cast<int>(std::min_element(last.best.begin(), last.best.end()) -
                                        last.best.begin());
      std::vector<int> chain(N_ + 1, -1);
      chain[N_] = best;
      for (int k = N_; k >= 2; --k) chain[k - 1] = layers_[k].pred[chain[k]];
      dive_ = pathOf(chain);
      upper_ = last.best[best];
    }
    resetLayers();
    stats_.assign(N_, PreplanLayerStats{});
    kept_.clear();
    return true;
  }

  /// The steps of the path through node chain[k] of each layer k, with its exact edges.
  std::vector<DiveStep> pathOf(const std::vector<int>& chain) {
    std::vector<DiveStep> path;
    for (int k = 1; k <= N_; ++k) {
      const LayerNodes& L = layers_[k];
      const int j = chain[k];
      DiveStep st;
      st.pos = L.pos[j];
      st.cell = L.cell[j];
      st.idx = L.idx[j];
      st.phi = L.phi[j];
      st.psi = L.psi[j];
      st.edge = k == 1 ? edgeFromSource(j) : edgeBetween(k, chain[k - 1], j);
      path.push_back(st);
    }
    return path;
  }

  // ---------------------------------------------------------------- graph and DP
  mrpt::graphs::TNodeID globalId(int k, int j) const {
    mrpt::graphs::TNodeID id = 1;
    for (int m = 1; m < k; ++m) id += layers_[m].size();
    return id + static_cast<mrpt::graphs::TNodeID>(j);
  }

  void firstLayer() {
    LayerNodes& L = layers_[1];
    PreplanLayerStats& st = stats_[0];
    const double phi0 = phiAt(*col_, v0_);
    const double d2max = o_.d_max * o_.d_max;
    for (std::size_t j = 0; j < L.size(); ++j) {
      if ((L.pos[j] - v0_).squaredNorm() > d2max) continue;
      if (budget_ && budget_->exhausted()) return;
      if (bounded_ && std::isfinite(upper_) &&
          beyondUpper(fromStart(1, L.pos[j]) + L.node[j] + L.togo[j])) {
        ++st.pruned_nodes;  // even a free first edge could not beat the incumbent
        continue;
      }
      if (!ensureVisible(1, static_cast<int>(j))) continue;
      ++st.pairs_in_range;
      ++st.evaluated;
      if (budget_) budget_->spend();
      if (!edgeFramed(1, v0_, L.pos[j])) {
        ++st.rejected_edge_framing;
        continue;
      }
      PreplanEdge e;
      if (!sourceEdge(static_cast<int>(j), e)) {
        ++st.rejected_edge_visibility;
        continue;
      }
      if (!clear(v0_, L.pos[j], phi0, L.phi[j])) {
        ++st.rejected_edge_clearance;
        continue;
      }
      L.best[j] = e.cost;
      ++st.edges;
      if (o_.keep_graph) kept_.push_back({0, globalId(1, static_cast<int>(j)), e});
    }
    for (double b : L.best) st.reachable_nodes += std::isfinite(b) ? 1 : 0;
  }

  struct Offset {
    int d[3];
    double len, lb;
    std::ptrdiff_t pad_delta;  ///< index shift in the padded reachability map
  };

  /// Reachable nodes of layer k-1 on the lattice padded by the offset radius on every side,
  /// so that every offset lookup stays inside the array (no bounds tests in the scan).
  void buildReachMap(const LayerNodes& P) {
    const int R = stencil_radius_;
    for (int a = 0; a < 3; ++a) pad_n_[a] = lat_.n[a] + 2 * R;
    reach_pad_.assign(static_cast<std::size_t>(pad_n_[0]) * pad_n_[1] * pad_n_[2], -1);
    for (std::size_t i = 0; i < P.size(); ++i)
      if (std::isfinite(P.best[i])) reach_pad_[padIndex(P.cell[i])] = static_cast<int>(i);
  }
  std::ptrdiff_t padIndex(const std::array<int, 3>& c) const {
    const int R = stencil_radius_;
    return (c[0] + R) + static_cast<std::ptrdiff_t>(pad_n_[0]) *
                            ((c[1] + R) + static_cast<std::ptrdiff_t>(pad_n_[1]) * (c[2] + R));
  }

  /// The stencil table for the lattice offsets within d_max (built lazily per offset).
  void prepareStencils() {
    stencil_radius_ = static_cast<int>(std::floor(o_.d_max / lat_.h + 1e-9));
  }

  /// The lattice offsets within d_max (with their lengths), and their distinct lengths with
  /// how many offsets have each. They depend on the lattice step, d_max and the offset radius
  /// only, so they are kept from one preplan to the next of the same thread while those stay.
  struct OffsetGeometry {
    double h = 0, d_max = 0;
    int R = -1;
    std::vector<Offset> offsets;                          // lb and pad_delta unset
    std::vector<std::pair<double, std::size_t>> lengths;  // distinct lengths, counts
  };
  void prepareOffsetGeometry() {
    prepareStencils();
    if (offset_geom_ && offset_geom_->R == stencil_radius_) return;
    thread_local OffsetGeometry kept;
    const int R = stencil_radius_;
    if (kept.h != lat_.h || kept.d_max != o_.d_max || kept.R != R) {
      kept.h = lat_.h;
      kept.d_max = o_.d_max;
      kept.R = R;
      const double d2max = o_.d_max * o_.d_max;
      kept.offsets.clear();
      std::map<int, std::size_t> by_norm2;
      for (int z = -R; z <= R; ++z)
        for (int y = -R; y <= R; ++y)
          for (int x = -R; x <= R; ++x) {
            const int n2 = x * x + y * y + z * z;
            const double len = lat_.h * std::sqrt(double(n2));
            if (len * len > d2max * (1 + 1e-12)) continue;
            kept.offsets.push_back({{x, y, z}, len, 0, 0});
            ++by_norm2[n2];
          }
      kept.lengths.clear();
      for (const auto& [n2, count] : by_norm2)
        kept.lengths.emplace_back(lat_.h * std::sqrt(double(n2)), count);
    }
    offset_geom_ = &kept;
  }

  /// The offsets into layer k with a finite cost bound, and the smallest bound.
  void buildOffsets(int k) {
    prepareOffsetGeometry();
    offsets_.clear();
    for (const Offset& g : offset_geom_->offsets) {
      const double lb = costLowerBound(k, g.len);
      if (!std::isfinite(lb)) continue;  // proven inadmissible (e.g. zero length, paper c_v)
      offsets_.push_back({{g.d[0], g.d[1], g.d[2]}, g.len, lb, 0});
    }
  }

  /// The smallest finite offset bound into layer k (inf: none) and the number of such offsets,
  /// from the distinct offset lengths.
  std::pair<double, std::size_t> offsetBounds(int k) {
    prepareOffsetGeometry();
    double g = kInf;
    std::size_t count = 0;
    for (const auto& [len, n] : offset_geom_->lengths) {
      const double lb = costLowerBound(k, len);
      if (!std::isfinite(lb)) continue;
      g = std::min(g, lb);
      count += n;
    }
    return {g, count};
  }

  /// Lower bounds H_k of the cost from any node of layer k to the end (every further edge
  /// costs at least the smallest offset bound plus the smallest tracking term of its head).
  void computeCostToGo() {
    cost_to_go_.assign(N_ + 1, 0.0);
    for (int m = N_; m >= 2; --m) {
      const double g = offsetBounds(m).first;
      double n = kInf;
      for (double t : layers_[m].node) n = std::min(n, t);
      cost_to_go_[m - 1] = cost_to_go_[m] + g + n;
    }
  }

  /// Minimum best cost of the reachable nodes of P per coarse block of R^3 lattice cells.
  void buildCoarseMin(const LayerNodes& P) {
    const int R = std::max(1, stencil_radius_);
    for (int a = 0; a < 3; ++a) coarse_n_[a] = lat_.n[a] / R + 1;
    coarse_min_.assign(static_cast<std::size_t>(coarse_n_[0]) * coarse_n_[1] * coarse_n_[2], kInf);
    for (std::size_t i = 0; i < P.size(); ++i) {
      if (!std::isfinite(P.best[i])) continue;
      double& m = coarse_min_[coarseIndex(P.cell[i][0] / R, P.cell[i][1] / R, P.cell[i][2] / R)];
      m = std::min(m, P.best[i]);
    }
  }
  /// The tails grouped by the blocks of buildCoarseMin, each block's in ascending best cost.
  void buildTailBlocks(const LayerNodes& P, const std::vector<int>& tails) {
    const int B = std::max(1, stencil_radius_);
    const std::size_t blocks = static_cast<std::size_t>(coarse_n_[0]) * coarse_n_[1] * coarse_n_[2];
    std::vector<std::pair<std::size_t, int>> keyed;
    keyed.reserve(tails.size());
    for (int i : tails)
      keyed.emplace_back(coarseIndex(P.cell[i][0] / B, P.cell[i][1] / B, P.cell[i][2] / B), i);
    std::sort(keyed.begin(), keyed.end(), [&](const auto& a, const auto& b) {
      return a.first != b.first ? a.first < b.first : P.best[a.second] < P.best[b.second];
    });
    block_start_.assign(blocks + 1, 0);
    block_tails_.clear();
    for (const auto& [blk, i] : keyed) {
      ++block_start_[blk + 1];
      block_tails_.push_back(i);
    }
    for (std::size_t b = 0; b < blocks; ++b) block_start_[b + 1] += block_start_[b];
  }

  std::size_t coarseIndex(int x, int y, int z) const {
    return static_cast<std::size_t>(x) + static_cast<std::size_t>(coarse_n_[0]) *
                                             (y + static_cast<std::size_t>(coarse_n_[1]) * z);
  }
  /// min best cost over the reachable nodes of P within R lattice steps (per axis) of cell c.
  double nearbyMin(const std::array<int, 3>& c) const {
    const int R = std::max(1, stencil_radius_);
    const int cx = c[0] / R, cy = c[1] / R, cz = c[2] / R;
    double m = kInf;
    for (int z = std::max(0, cz - 1); z <= std::min(coarse_n_[2] - 1, cz + 1); ++z)
      for (int y = std::max(0, cy - 1); y <= std::min(coarse_n_[1] - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(coarse_n_[0] - 1, cx + 1); ++x)
          m = std::min(m, coarse_min_[coarseIndex(x, y, z)]);
    return m;
  }

  /// True when `lower` (a lower bound of a full path's cost) proves the path no better than
  /// the stage-A path; the margin keeps that path itself (equal bounds, rounding) alive.
  bool beyondUpper(double lower) const { return lower > upperCut(); }
  /// The value a lower bound must exceed for beyondUpper.
  double upperCut() const {
    const double u = std::min(upper_, last_upper_);
    return u + kBoundMargin * std::max(1.0, std::abs(u));
  }

  /// Connects layer k to layer k-1 (whose best costs are final). False when the budget ran
  /// out before every node of layer k was done.
  bool connectLayer(int k, bool band) {
    LayerNodes& L = layers_[k];
    LayerNodes& P = layers_[k - 1];
    PreplanLayerStats& st = stats_[k - 1];
    // The reachable tails: looked up per offset in a padded map, or (when there are fewer
    // tails than offsets) scanned as a list.
    std::vector<int> tails;
    for (std::size_t i = 0; i < P.size(); ++i)
      if (std::isfinite(P.best[i])) tails.push_back(static_cast<int>(i));
    const auto [g_min, offset_count] = offsetBounds(k);
    const bool by_list = bounded_ && (stride_ > 1 || tails.size() < offset_count);
    if (by_list) {
      offsets_.clear();
    } else {
      buildOffsets(k);
      buildReachMap(P);
    }
    const bool bounded = !band && std::isfinite(upper_);
    const double H = bounded ? cost_to_go_[k] : 0.0;
    if (bounded || by_list) buildCoarseMin(P);
    if (by_list) buildTailBlocks(P, tails);
    for (Offset& off : offsets_)
      off.pad_delta = off.d[0] + static_cast<std::ptrdiff_t>(pad_n_[0]) *
                                     (off.d[1] + static_cast<std::ptrdiff_t>(pad_n_[1]) * off.d[2]);
    const int R = stencil_radius_;
    const double d2max = o_.d_max * o_.d_max * (1 + 1e-12);
    struct Cand {
      double lb;
      int i;
    };
    std::vector<Cand> cands;
    cands.reserve(offset_count);
    std::vector<std::pair<double, std::size_t>> costed;  // (cost, position in cands), a heap
    // Last layer of the costed search: a node's best cost is a complete path's, so the least
    // one found so far bounds the optimum like the incumbent (last_upper_), and the nodes are
    // taken in ascending lower bound so that it falls early. Every node that could beat it is
    // still solved exactly; the others' best costs are upper bounds, as for pruned pairs.
    const bool last_cut = bounded && bounded_ && !feasibility_ && k == N_;
    struct ResetCut {
      double& cut;
      ~ResetCut() { cut = kInf; }
    } reset_cut{last_upper_};
    std::vector<std::pair<double, int>> order;
    if (last_cut) {
      order.reserve(L.size());
      for (std::size_t jj = 0; jj < L.size(); ++jj)
        order.emplace_back(nearbyMin(L.cell[jj]) + L.node[jj], static_cast<int>(jj));
      std::stable_sort(order.begin(), order.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
    }
    for (std::size_t jj = 0; jj < L.size(); ++jj) {
      const int j = last_cut ? order[jj].second : static_cast<int>(jj);
      const auto& cj = L.cell[j];
      cands.clear();
      L.best[j] = kInf;
      L.pred[j] = -1;
      if (budget_ && budget_->exhausted()) return false;
      if (band && L.tracking[j] > band_) continue;
      const double Hj = bounded_ ? std::max(H, L.togo[j]) : H;
      const double cut = upperCut();  // beyondUpper's threshold while node j is solved
      if (bounded && nearbyMin(cj) + g_min + L.node[j] + Hj > cut) {
        ++st.pruned_nodes;
        continue;
      }
      std::size_t arg = 0;
      auto visit = [&](int i, double off_lb) {
        const double lb = P.best[i] + off_lb + L.node[j];
        if (bounded && lb + Hj > cut) {
          ++st.pairs_in_range;
          ++st.pruned_by_bound;
          return;
        }
        if (!cands.empty() && lb < cands[arg].lb) arg = cands.size();
        cands.push_back({lb, i});
      };
      if (by_list) {
        // The tails in the 27 blocks around j, each block's in ascending best cost: a block's
        // scan stops at the first tail whose bound cannot beat the incumbent.
        std::size_t scanned = 0;
        const int B = std::max(1, R);
        const int bx = cj[0] / B, by = cj[1] / B, bz = cj[2] / B;
        for (int z = std::max(0, bz - 1); z <= std::min(coarse_n_[2] - 1, bz + 1); ++z)
          for (int y = std::max(0, by - 1); y <= std::min(coarse_n_[1] - 1, by + 1); ++y)
            for (int x = std::max(0, bx - 1); x <= std::min(coarse_n_[0] - 1, bx + 1); ++x) {
              const std::size_t blk = coarseIndex(x, y, z);
              for (std::size_t q = block_start_[blk]; q < block_start_[blk + 1]; ++q) {
                const int i = block_tails_[q];
                if (bounded && P.best[i] + g_min + L.node[j] + Hj > cut) break;
                ++scanned;
                const auto& ci = P.cell[i];
                const int dx = cj[0] - ci[0], dy = cj[1] - ci[1], dz = cj[2] - ci[2];
                const double len2 = lat_.h * lat_.h * double(dx * dx + dy * dy + dz * dz);
                if (len2 > d2max) continue;
                const double lb = costLowerBound(k, std::sqrt(len2));
                if (std::isfinite(lb)) visit(i, lb);
              }
            }
        if (budget_) budget_->spend(scanned / 16 + 1);
      } else {
        const int* reach = reach_pad_.data() + padIndex(cj);
        for (const Offset& off : offsets_) {
          const int i = reach[-off.pad_delta];
          if (i >= 0) visit(i, off.lb);
        }
        if (budget_) budget_->spend(offsets_.size() / 16 + 1);
      }
      if (cands.empty() || (!feasibility_ && !ensureVisible(k, j))) continue;
      st.pairs_in_range += cands.size();
      double best = kInf;
      int pred = -1;
      auto consider = [&](const Cand& c) {
        ++st.evaluated;
        if (budget_) budget_->spend();
        if (budget_ && budget_->exhausted()) return;
        if (!edgeFramed(k, P.pos[c.i], L.pos[j])) {
          ++st.rejected_edge_framing;
          return;
        }
        PreplanEdge e;
        if (!latticeEdge(k, c.i, j, e)) {
          ++st.rejected_edge_visibility;
          return;
        }
        const double total = P.best[c.i] + e.cost;
        if (o_.prune_by_bounds && !(total < best)) {
          ++st.not_improving;
          return;
        }
        if (!clear(P.pos[c.i], L.pos[j], P.phi[c.i], L.phi[j])) {
          ++st.rejected_edge_clearance;
          return;
        }
        ++st.edges;
        if (o_.keep_graph) kept_.push_back({globalId(k - 1, c.i), globalId(k, j), e});
        if (total < best) best = total, pred = c.i;
      };
      if (feasibility_) {
        // The first feasible edge decides: tails in ascending bound, sorted in growing chunks,
        // the framing window (cheap) tested first and the node's psi once a tail passes it.
        const auto by_lb = [](const Cand& a, const Cand& b) { return a.lb < b.lb; };
        bool seen = false;
        for (std::size_t q = 0, sorted = 0; q < cands.size() && !std::isfinite(best); ++q) {
          if (q >= sorted) {
            const std::size_t n = std::min(cands.size(), std::max<std::size_t>(8, 2 * sorted));
            std::nth_element(cands.begin() + sorted, cands.begin() + (n - 1), cands.end(), by_lb);
            std::sort(cands.begin() + sorted, cands.begin() + n, by_lb);
            sorted = n;
          }
          if (!edgeFramed(k, P.pos[cands[q].i], L.pos[j])) {
            ++st.rejected_edge_framing;
            continue;
          }
          if (!seen) {
            seen = true;
            if (!ensureVisible(k, j)) break;
          }
          consider(cands[q]);
          if (exhausted()) break;
        }
      } else if (o_.prune_by_bounds && bounded_ && !o_.keep_graph) {
        // Ascending bound, the clearance deferred: the tails are costed until the bound of the
        // next cannot beat the cheapest costed edge, whose clearance is then checked; a blocked
        // one is dropped and the scan goes on against the next cheapest. The result is the
        // cheapest clear edge (the first in this order among equal costs), the same as checking
        // every improving edge as it comes, with one clearance check per node when it is clear.
        std::sort(cands.begin(), cands.end(),
                  [](const Cand& a, const Cand& b) { return a.lb < b.lb; });
        costed.clear();
        const auto cheapest_first = std::greater<std::pair<double, std::size_t>>();
        std::size_t q = 0;
        for (;;) {
          double bound = costed.empty() ? kInf : costed.front().first;
          for (; q < cands.size() && cands[q].lb < bound; ++q) {
            if (bounded && cands[q].lb + Hj > cut) {
              st.pruned_by_bound += cands.size() - q;
              q = cands.size();
              break;
            }
            const int i = cands[q].i;
            ++st.evaluated;
            if (budget_) budget_->spend();
            if (exhausted()) return false;  // node j is not final
            if (!edgeFramed(k, P.pos[i], L.pos[j])) {
              ++st.rejected_edge_framing;
              continue;
            }
            PreplanEdge e;
            if (!latticeEdge(k, i, j, e)) {
              ++st.rejected_edge_visibility;
              continue;
            }
            costed.emplace_back(P.best[i] + e.cost, q);
            std::push_heap(costed.begin(), costed.end(), cheapest_first);
            bound = costed.front().first;
          }
          if (costed.empty()) break;
          std::pop_heap(costed.begin(), costed.end(), cheapest_first);
          const auto [total, qc] = costed.back();
          costed.pop_back();
          const int i = cands[qc].i;
          if (!clear(P.pos[i], L.pos[j], P.phi[i], L.phi[j])) {
            ++st.rejected_edge_clearance;
            continue;
          }
          ++st.edges;
          best = total;
          pred = i;
          break;
        }
        st.not_improving += costed.size();
        st.pruned_by_bound += cands.size() - q;
      } else if (o_.prune_by_bounds && bounded_) {
        // Ascending bound: once one cannot beat the best found, none of the rest can.
        std::sort(cands.begin(), cands.end(),
                  [](const Cand& a, const Cand& b) { return a.lb < b.lb; });
        for (std::size_t q = 0; q < cands.size(); ++q) {
          if (cands[q].lb >= best || (bounded && cands[q].lb + Hj > cut)) {
            st.pruned_by_bound += cands.size() - q;
            break;
          }
          consider(cands[q]);
        }
      } else if (o_.prune_by_bounds) {
        if (!cands.empty()) {
          consider(cands[arg]);
          for (std::size_t q = 0; q < cands.size(); ++q) {
            if (q == arg) continue;
            if (cands[q].lb >= best) {
              ++st.pruned_by_bound;
              continue;
            }
            consider(cands[q]);
          }
        }
      } else {
        for (const Cand& c : cands) consider(c);
      }
      if (exhausted()) return false;  // node j is not final
      L.best[j] = best;
      L.pred[j] = pred;
      if (std::isfinite(best)) ++st.reachable_nodes;
      if (last_cut) last_upper_ = std::min(last_upper_, best);
    }
    return true;
  }

  void exportGraph(PreplanResult& res, const std::vector<int>& chain) {
    // Nodes found invisible by the lazy check are left out; ids are renumbered densely.
    std::vector<mrpt::graphs::TNodeID> remap(1, 0);
    res.nodes.clear();
    PreplanNode src;
    src.position = toTPoint(v0_);
    src.layer = 0;
    src.phi = phiAt(*col_, v0_);
    src.psi = kNaN;
    src.best_cost = 0;
    res.nodes.push_back(src);
    const mrpt::graphs::TNodeID kDropped = std::numeric_limits<mrpt::graphs::TNodeID>::max();
    for (int k = 1; k <= N_; ++k) {
      const LayerNodes& L = layers_[k];
      for (std::size_t j = 0; j < L.size(); ++j) {
        if (L.vis_state[j] < 0) {
          remap.push_back(kDropped);
          continue;
        }
        remap.push_back(res.nodes.size());
        PreplanNode n;
        n.position = toTPoint(L.pos[j]);
        n.layer = k;
        n.phi = L.phi[j];
        n.psi = L.psi[j];
        n.best_cost = L.best[j];
        res.nodes.push_back(n);
      }
    }
    for (KeptEdge& e : kept_) e.from = remap[e.from], e.to = remap[e.to];
    std::sort(kept_.begin(), kept_.end(), [](const KeptEdge& a, const KeptEdge& b) {
      return a.from != b.from ? a.from < b.from : a.to < b.to;
    });
    res.graph.clearEdges();
    for (const KeptEdge& e : kept_) res.graph.insertEdgeAtEnd(e.from, e.to, e.e);
    res.optimal_path.clear();
    res.optimal_path.push_back(0);
    for (int k = 1; k <= N_; ++k) res.optimal_path.push_back(remap[globalId(k, chain[k])]);
  }

  const PreplanInput& in_;
  const PreplanOptions& o_;
  Budget* budget_ = nullptr;      // search = bounded with a budget; nullptr: none
  bool bounded_ = false;          // search = bounded
  std::vector<double> edge_min_;  // edgeBoundMin per layer
  std::vector<double> psi_product_, psi_root_, mean_bound_;  // prepareEdgeBounds per layer
  std::vector<DiveStep> dive_;          // the incumbent's path (search = bounded)
  std::vector<DiveRank> dive_options_;  // diveLayer's ranked lattice points (kept allocated)
  int stride_ = 1;                      // 2: candidates on the coarse lattice only (coarsePass)
  bool feasibility_ = false;            // connectLayer stops at a node's first feasible edge
  std::vector<std::optional<Eigen::Vector3d>> follow_;  // the previous plan at t_1..t_N
  std::size_t follow_dives_ = 0, follow_wins_ = 0;
  std::size_t backtracks_ = 0;  // dive: alternatives tried after a layer without a step
  const Esdf* col_ = nullptr;
  const Esdf* vis_ = nullptr;
  Eigen::Vector3d v0_;
  std::vector<Eigen::Vector3d> targets_;  // index 0: x^_{p,0}
  std::vector<double> psi_bound_;
  int N_ = 0;
  bool paper_ = true, exact_psi_ = false;
  bool framed_ = false;                 // footage with a camera: framing window
  double elev_lo_ = 0, elev_hi_ = 0;    // [rad] candidate elevation window
  double dep_lo_ = 0, dep_hi_ = 0;      // [rad] camera depression window (edges)
  double pitch_lo_ = 0, pitch_hi_ = 0;  // [rad] depressions of the desired image ray
  double w_c_ = 0, w_r_ = 0;            // consistency and recovery framing weights in use
  double w_m_ = 0;                      // motion weight in use (footage)
  double w_t_ = 0;                      // travel weight in use (footage, the target turning)
  double psi0_ = kNaN;                  // psi of v_0 for x^_{p,0} (motion gate; NaN: unused)

  // The sines of the elevation window (candidateAt) and of the depression window (edgeFramed),
  // computed once per preplan.
  double sin_elev_lo_ = 0, sin_elev_hi_ = 0;
  double sin_dep_lo_ = -kInf, sin_dep_hi_ = kInf;

  // paper_ above: the squared interval ||Delta||^2 (reference_code: unsquared).
  bool mean_psi_ = false;  // c_v from the means of psi along the edge, not the integrals
  double w_v_ = 0;         // weight of c_v (footage, mean: w_v / visibility_length)

  std::vector<std::optional<Eigen::Vector3d>> previous_;
  std::vector<double> gl_x_, gl_w_;
  Level lv_{};
  Lattice lat_;
  GridGeometry geom_;
  PsiCache& psi_cache_ = psiCache();  // lattice psi per target (the thread's, reset per lattice)
  std::vector<LayerNodes> layers_;
  std::vector<PreplanLayerStats> stats_;
  std::vector<KeptEdge> kept_;
  std::vector<Offset> offsets_;
  const OffsetGeometry* offset_geom_ = nullptr;  // every offset within d_max (thread's cache)
  std::vector<int> reach_pad_;
  double upper_ = kInf, band_ = kInf;
  double last_upper_ = kInf;  // connectLayer, last layer: the least best cost found so far
  std::vector<double> cost_to_go_, coarse_min_;
  std::vector<std::size_t> block_start_;  // tails of each block: block_tails_[start[b], start[b+1])
  std::vector<int> block_tails_;
  int coarse_n_[3] = {0, 0, 0};
  int pad_n_[3] = {0, 0, 0};
  int stencil_radius_ = -1;
  std::vector<double> breaks_;
  std::size_t psi_evals_ = 0;
  ClearanceStats clear_stats_;
};

/// Corridor box of segment a->b, certified phi >= margin, narrowed if needed.
void addCorridor(const Esdf& col, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const PreplanOptions& o, PreplanResult& res) {
  OrientedBox box = OrientedBox::aroundSegment(a, b, o.r_c);
  BoxClearance c = certifyBoxClearance(col, box, o.corridor_margin, kBoxBudget);
  bool shrunk = false;
  if (!c.certified) {
    // First drop the end caps (the box then spans exactly the segment), then halve the width.
    shrunk = true;
    box.half_extents.x() = std::max(0.5 * (b - a).norm(), box.half_extents.y());
    c = certifyBoxClearance(col, box, o.corridor_margin, kBoxBudget);
    for (int h = 0; h < kMaxBoxHalvings && !c.certified; ++h) {
      box.half_extents.y() *= 0.5;
      box.half_extents.z() *= 0.5;
      if ((b - a).norm() == 0.0) box.half_extents.x() *= 0.5;
      c = certifyBoxClearance(col, box, o.corridor_margin, kBoxBudget);
    }
  }
  Eigen::Matrix<double, 6, 3> A;
  Eigen::Matrix<double, 6, 1> bb;
  box.halfspaces(A, bb);
  res.corridors.push_back(box);
  res.A.push_back(A);
  res.b.push_back(bb);
  res.corridor_clearance.push_back(c.certified ? c.lower_bound : c.witness);
  res.corridor_certified.push_back(c.certified);
  res.corridor_shrunk.push_back(shrunk);
  res.segment_clearance.push_back(segmentMinDistance(col, a, b));
}

void buildCorridors(const Esdf& col, const Eigen::Vector3d& v0, const PreplanOptions& o,
                    PreplanResult& res) {
  res.corridors.clear();
  res.A.clear();
  res.b.clear();
  res.corridor_clearance.clear();
  res.corridor_certified.clear();
  res.corridor_shrunk.clear();
  res.segment_clearance.clear();
  Eigen::Vector3d prev = v0;
  for (const auto& v : res.viewpoints) {
    addCorridor(col, prev, eig(v), o, res);
    prev = eig(v);
  }
}

std::string inputProblem(const PreplanInput& in) {
  if (in.targets.empty()) return "no predicted target points";
  if (!finitePoint(in.chaser)) return "chaser position is not finite";
  for (std::size_t k = 0; k < in.targets.size(); ++k)
    if (!finitePoint(in.targets[k]))
      return "target point " + std::to_string(k + 1) + " is not finite";
  if (in.target_start && !finitePoint(*in.target_start)) return "target start point is not finite";
  if (in.previous.size() > in.targets.size())
    return "more previous plan points (" + std::to_string(in.previous.size()) +
           ") than target points (" + std::to_string(in.targets.size()) + ")";
  for (std::size_t k = 0; k < in.previous.size(); ++k)
    if (in.previous[k] && !finitePoint(*in.previous[k]))
      return "previous plan point " + std::to_string(k + 1) + " is not finite";
  if (!in.collision->contains(in.chaser))
    return "chaser " + in.chaser.asString() + " is outside the map";
  return {};
}

}  // namespace

const char* toString(PreplanStatus s) {
  switch (s) {
    case PreplanStatus::kOptimal:
      return "optimal";
    case PreplanStatus::kRelaxedFraming:
      return "relaxed_framing";
    case PreplanStatus::kRelaxedVisibility:
      return "relaxed_visibility";
    case PreplanStatus::kRelaxedDistance:
      return "relaxed_distance";
    case PreplanStatus::kHoldNoPath:
      return "hold_no_path";
    case PreplanStatus::kHoldUnsafeStart:
      return "hold_unsafe_start";
    case PreplanStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

std::string PreplanResult::statusString() const {
  return std::string(toString(status)) + ": " + message;
}

std::size_t PreplanResult::totalNodes() const {
  std::size_t n = 0;
  for (const auto& l : layers) n += l.nodes;
  return n;
}
std::size_t PreplanResult::totalEdges() const {
  std::size_t n = 0;
  for (const auto& l : layers) n += l.edges;
  return n;
}
std::size_t PreplanResult::totalPairs() const {
  std::size_t n = 0;
  for (const auto& l : layers) n += l.pairs_in_range;
  return n;
}
std::size_t PreplanResult::totalPrunedByBound() const {
  std::size_t n = 0;
  for (const auto& l : layers) n += l.pruned_by_bound;
  return n;
}

PreplanResult preplan(const PreplanInput& input, const PreplanOptions& options) {
  const auto t0 = Clock::now();
  options.validate("preplanner");
  if (!input.collision || input.collision->empty())
    throw std::invalid_argument("preplan: input.collision must point to a non-empty Esdf");
  if (input.visibility && input.visibility->empty())
    throw std::invalid_argument("preplan: input.visibility points to an empty Esdf");
  PreplanResult res;
  const std::string bad = inputProblem(input);
  if (!bad.empty()) {
    res.status = PreplanStatus::kInvalidInput;
    res.message = bad;
    res.timings.total_ms = msSince(t0);
    return res;
  }
  const Esdf& col = *input.collision;
  const Eigen::Vector3d v0 = eig(input.chaser);
  const int N = static_cast<int>(input.targets.size());
  auto hold = [&](PreplanStatus s, const std::string& msg) {
    res.status = s;
    res.message = msg;
    res.viewpoints.assign(N, input.chaser);
    res.edge_costs.assign(N, PreplanEdge{});
    res.viewpoint_visibility.assign(N, kNaN);
    res.cost = 0;
    res.terms = PreplanCostTerms{};
    const auto tc = Clock::now();
    buildCorridors(col, v0, options, res);
    res.timings.corridors_ms = msSince(tc);
  };
  const double phi0 = phiAt(col, v0);
  if (phi0 < options.r_safe) {
    std::ostringstream os;
    os << "phi(v_0) = " << phi0 << " < r_safe = " << options.r_safe;
    hold(PreplanStatus::kHoldUnsafeStart, os.str());
    res.timings.total_ms = msSince(t0);
    return res;
  }
  std::vector<Level> levels;
  if (options.cost == PreplanOptions::CostVariant::kFootage && input.camera)
    levels.push_back({PreplanStatus::kOptimal, options.visibility_threshold, options.d_l,
                      options.d_u, -kInf, true});
  levels.push_back({levels.empty() ? PreplanStatus::kOptimal : PreplanStatus::kRelaxedFraming,
                    options.visibility_threshold, options.d_l, options.d_u, -kInf, false});
  levels.push_back({PreplanStatus::kRelaxedVisibility, -kInf, options.d_l, options.d_u,
                    options.relaxed_psi_floor, false});
  levels.push_back({PreplanStatus::kRelaxedDistance, -kInf, options.relaxed_d_l,
                    options.relaxed_d_u, options.relaxed_psi_floor, false});
  // The budget covers the whole search (lattice, candidates, psi, dive, graph); the corridors
  // get the rest of the wall clock.
  const bool bounded = options.search == PreplanOptions::Search::kBounded;
  const double seconds = options.budgetSeconds(0.0);
  std::optional<Clock::time_point> deadline;
  if (bounded && seconds > 0)
    deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                        std::chrono::duration<double>(kSearchShare * seconds));
  Budget budget(deadline, bounded ? static_cast<std::size_t>(options.work_budget) : 0);
  Planner planner(input, options, bounded ? &budget : nullptr);
  std::string reasons;
  bool ok = false;
  bool cut = false;  // a stricter level was left undecided by its share of the budget
  for (std::size_t li = 0; li < levels.size(); ++li) {
    const Level& lv = levels[li];
    // A level whose dive found no path may use half of what is left (the last level all of it)
    // before it leaves the rest to the relaxations: a relaxed plan rather than none. A level
    // whose dive found a path keeps the whole budget.
    budget.startLevel(li + 1 < levels.size() ? kLevelShare : 1.0);
    std::string why;
    if (planner.solve(lv, res, why)) {
      res.status = lv.status;
      res.budget_limited = res.budget_limited || cut;
      std::ostringstream os;
      if (res.budget_limited && !cut)
        os << "best path within the budget, proven gap " << res.gap() << " (lower bound "
           << res.lower_bound << ")";
      else if (res.budget_limited && res.gap() > 0)
        os << "best path of this level within the budget, proven gap " << res.gap()
           << " (lower bound " << res.lower_bound << ")";
      else if (res.budget_limited)
        os << "exact optimum of this level (a stricter level was undecided within the budget)";
      else
        os << "exact optimum";
      if (!reasons.empty()) os << " after relaxation (" << reasons << ")";
      res.message = os.str();
      ok = true;
      break;
    }
    reasons += (reasons.empty() ? "" : "; ") + std::string(toString(lv.status)) + ": " + why;
    cut = cut || planner.exhausted();
    if (budget.spent()) break;  // no budget left for a relaxation
  }
  res.timings.psi_evaluations = planner.psiEvaluations();
  res.timings.exact_clearance_checks = planner.exactClearanceChecks();
  res.timings.previous_dives = planner.previousDives();
  res.timings.previous_incumbents = planner.previousIncumbents();
  res.timings.dive_backtracks = planner.diveBacktracks();
  res.timings.work = budget.work();
  if (!ok) {
    hold(PreplanStatus::kHoldNoPath, reasons);
    res.budget_limited = budget.spent();  // the budget, not the problem, left no path
  } else {
    const auto tc = Clock::now();
    buildCorridors(col, v0, options, res);
    res.timings.corridors_ms = msSince(tc);
  }
  res.timings.total_ms = msSince(t0);
  return res;
}

double searchLayeredGraph(const PreplanGraph& graph, const std::vector<PreplanNode>& nodes,
                          std::vector<mrpt::graphs::TNodeID>* path) {
  std::vector<double> best(nodes.size(), kInf);
  std::vector<mrpt::graphs::TNodeID> pred(nodes.size(), 0);
  if (nodes.empty()) return kInf;
  best[0] = 0.0;
  // Tails of earlier layers have smaller ids, so each tail is final before its edges are read.
  for (const auto& [ids, e] : graph.edges) {
    const double c = best[ids.first] + e.cost;
    if (c < best[ids.second]) best[ids.second] = c, pred[ids.second] = ids.first;
  }
  int last = 0;
  for (const auto& n : nodes) last = std::max(last, n.layer);
  std::size_t arg = 0;
  double opt = kInf;
  for (std::size_t id = 0; id < nodes.size(); ++id)
    if (nodes[id].layer == last && best[id] < opt) opt = best[id], arg = id;
  if (path) {
    path->clear();
    if (std::isfinite(opt)) {
      for (std::size_t id = arg; id != 0; id = pred[id]) path->push_back(id);
      path->push_back(0);
      std::reverse(path->begin(), path->end());
    }
  }
  return opt;
}

void writeGraphviz(const PreplanResult& result, std::ostream& out) {
  // Written here rather than with CDirectedGraph::saveAsDot: MRPT 2.5's saveAsDot drops the
  // node properties (it tests node_props.empty() the wrong way round).
  std::vector<bool> on_path(result.nodes.size(), false);
  for (auto id : result.optimal_path)
    if (id < on_path.size()) on_path[id] = true;
  auto name = [&](std::size_t id) {
    const PreplanNode& n = result.nodes[id];
    return n.layer == 0 ? std::string("v0")
                        : "L" + std::to_string(n.layer) + "_" + std::to_string(id);
  };
  out << "digraph preplan {\n  rankdir=LR;\n";
  for (std::size_t id = 0; id < result.nodes.size(); ++id) {
    const PreplanNode& n = result.nodes[id];
    out << "  \"" << name(id) << "\" [label=\"" << name(id) << "\\n(" << n.position.x << ", "
        << n.position.y << ", " << n.position.z << ")\\nbest " << n.best_cost << "\"";
    if (on_path[id]) out << ", style=bold, color=red";
    out << "];\n";
  }
  for (const auto& [ids, e] : result.graph.edges) {
    const bool path_edge = ids.first < on_path.size() && ids.second < on_path.size() &&
                           on_path[ids.first] && on_path[ids.second];
    out << "  \"" << name(ids.first) << "\" -> \"" << name(ids.second) << "\" [label=\"" << e.cost
        << "\"";
    if (path_edge) out << ", style=bold, color=red";
    out << "];\n";
  }
  out << "}\n";
}

}  // namespace cinechaser
