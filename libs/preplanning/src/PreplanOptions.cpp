#include <cinechaser/preplanning/PreplanOptions.h>
#include <mrpt/core/bits_math.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace cinechaser {

namespace {
using CostVariant = PreplanOptions::CostVariant;
using PsiIntegration = PreplanOptions::PsiIntegration;
using Search = PreplanOptions::Search;
using MotionTerm = PreplanOptions::MotionTerm;
using MotionNorm = PreplanOptions::MotionNorm;
using VisibilityTerm = PreplanOptions::VisibilityTerm;
const ChoiceNames<CostVariant> kCostVariantNames = {{CostVariant::kPaper, "paper"},
                                                    {CostVariant::kReferenceCode, "reference_code"},
                                                    {CostVariant::kFootage, "footage"}};
const ChoiceNames<PsiIntegration> kPsiIntegrationNames = {{PsiIntegration::kField, "field"},
                                                          {PsiIntegration::kExact, "exact"}};
const ChoiceNames<MotionTerm> kMotionTermNames = {{MotionTerm::kRelative, "relative"},
                                                  {MotionTerm::kLateral, "lateral"}};
const ChoiceNames<MotionNorm> kMotionNormNames = {{MotionNorm::kSquared, "squared"},
                                                  {MotionNorm::kLength, "length"}};
const ChoiceNames<VisibilityTerm> kVisibilityTermNames = {{VisibilityTerm::kMean, "mean"},
                                                          {VisibilityTerm::kIntegral, "integral"}};
const ChoiceNames<Search> kSearchNames = {{Search::kBounded, "bounded"},
                                          {Search::kExhaustive, "exhaustive"}};
constexpr const char* kAutoWord = "auto";

/// "auto" or a number of seconds; anything else is a ConfigError naming the key.
double parseBudget(const std::string& text, const std::string& section) {
  if (text == kAutoWord) return PreplanOptions::kAutoBudget;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  requireOption(end && end != text.c_str() && *end == '\0' && std::isfinite(v) && v >= 0, section,
                "time_budget", text, "must be auto or a number of seconds >= 0");
  return v;
}
}  // namespace

const char* toString(PreplanOptions::CostVariant variant) {
  return choiceName(variant, kCostVariantNames);
}

const char* toString(PreplanOptions::PsiIntegration integration) {
  return choiceName(integration, kPsiIntegrationNames);
}

const char* toString(PreplanOptions::MotionTerm motion) {
  return choiceName(motion, kMotionTermNames);
}

const char* toString(PreplanOptions::MotionNorm norm) { return choiceName(norm, kMotionNormNames); }

const char* toString(PreplanOptions::VisibilityTerm term) {
  return choiceName(term, kVisibilityTermNames);
}

const char* toString(PreplanOptions::Search search) { return choiceName(search, kSearchNames); }

void PreplanOptions::loadFromConfigFile(const mrpt::config::CConfigFileBase& cfg,
                                        const std::string& section) {
  MRPT_LOAD_CONFIG_VAR(N, int, cfg, section);
  MRPT_LOAD_CONFIG_VAR(resolution, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(d_des, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(d_max, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(d_l, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(d_u, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(r_safe, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(r_c, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(w_d, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(w_v, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR_DEGREES(elevation_min, cfg, section);
  MRPT_LOAD_CONFIG_VAR_DEGREES(elevation_max, cfg, section);
  MRPT_LOAD_CONFIG_VAR(visibility_threshold, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(min_altitude, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(max_altitude, double, cfg, section);
  loadChoice(cfg, section, "cost", cost, kCostVariantNames);
  loadChoice(cfg, section, "visibility_term", visibility_term, kVisibilityTermNames);
  MRPT_LOAD_CONFIG_VAR(visibility_length, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(w_c, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(w_recovery, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(w_m, double, cfg, section);
  loadChoice(cfg, section, "motion", motion, kMotionTermNames);
  loadChoice(cfg, section, "motion_norm", motion_norm, kMotionNormNames);
  MRPT_LOAD_CONFIG_VAR(motion_gate, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(w_travel, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(travel_slack, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR_DEGREES(travel_turn, cfg, section);
  loadChoice(cfg, section, "psi_integration", psi_integration, kPsiIntegrationNames);
  MRPT_LOAD_CONFIG_VAR(quadrature_points, int, cfg, section);
  MRPT_LOAD_CONFIG_VAR(prune_by_bounds, bool, cfg, section);
  MRPT_LOAD_CONFIG_VAR(keep_graph, bool, cfg, section);
  MRPT_LOAD_CONFIG_VAR(relaxed_d_l, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(relaxed_d_u, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(relaxed_psi_floor, double, cfg, section);
  MRPT_LOAD_CONFIG_VAR(corridor_margin, double, cfg, section);
  loadChoice(cfg, section, "search", search, kSearchNames);
  if (cfg.keyExists(section, "time_budget"))
    time_budget = parseBudget(cfg.read_string(section, "time_budget", kAutoWord), section);
  MRPT_LOAD_CONFIG_VAR(work_budget, int, cfg, section);
}

void PreplanOptions::saveToConfigFile(mrpt::config::CConfigFileBase& c,
                                      const std::string& s) const {
  MRPT_SAVE_CONFIG_VAR_COMMENT(N, "[-] N: number of layers (predicted target points)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(resolution, "[m] candidate lattice spacing");
  MRPT_SAVE_CONFIG_VAR_COMMENT(d_des, "[m] desired tracking distance");
  MRPT_SAVE_CONFIG_VAR_COMMENT(d_max, "[m] longest graph edge");
  MRPT_SAVE_CONFIG_VAR_COMMENT(d_l, "[m] smallest candidate-target distance");
  MRPT_SAVE_CONFIG_VAR_COMMENT(d_u, "[m] largest candidate-target distance");
  MRPT_SAVE_CONFIG_VAR_COMMENT(r_safe, "[m] clearance of candidates and edges");
  MRPT_SAVE_CONFIG_VAR_COMMENT(r_c, "[m] corridor half-width, < r_safe");
  MRPT_SAVE_CONFIG_VAR_COMMENT(w_d, "[-] tracking-distance weight");
  MRPT_SAVE_CONFIG_VAR_COMMENT(w_v, "[-] visibility weight");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("elevation_min", elevation_min,
                                       "[deg] smallest line-of-sight elevation");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("elevation_max", elevation_max,
                                       "[deg] largest line-of-sight elevation");
  MRPT_SAVE_CONFIG_VAR_COMMENT(visibility_threshold, "[m] candidates need psi > this");
  MRPT_SAVE_CONFIG_VAR_COMMENT(min_altitude, "[m] lowest viewpoint z");
  MRPT_SAVE_CONFIG_VAR_COMMENT(max_altitude, "[m] highest viewpoint z");
  saveChoice(c, s, "cost", cost, kCostVariantNames, choiceList(kCostVariantNames));
  saveChoice(c, s, "visibility_term", visibility_term, kVisibilityTermNames,
             choiceList(kVisibilityTermNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(visibility_length,
                               "[m] footage, mean: c_v is the integral term of an edge this long");
  MRPT_SAVE_CONFIG_VAR_COMMENT(w_c, "[1/m^2] footage: consistency weight (previous plan)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(w_recovery, "[1/rad^2] footage: framing weight while recovering");
  MRPT_SAVE_CONFIG_VAR_COMMENT(w_m,
                               "[1/m^2, motion_norm = length: 1/m] footage: weight (times w_v) of "
                               "the step relative to the target's");
  saveChoice(c, s, "motion", motion, kMotionTermNames, choiceList(kMotionTermNames));
  saveChoice(c, s, "motion_norm", motion_norm, kMotionNormNames, choiceList(kMotionNormNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(motion_gate,
                               "[m] footage: an edge gaining this much psi pays no motion term "
                               "(less in proportion; 0: no gate)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(w_travel,
                               "[1/m] footage: weight of the chaser's step beyond the target's "
                               "while the forecast turns (0: off)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(travel_slack,
                               "[-] footage: share of the target's step flown beyond it unpaid");
  MRPT_SAVE_CONFIG_VAR_DEGREES_COMMENT("travel_turn", travel_turn,
                                       "[deg] footage: the travel term acts when the forecast "
                                       "turns this much or more (0: always)");
  saveChoice(c, s, "psi_integration", psi_integration, kPsiIntegrationNames,
             choiceList(kPsiIntegrationNames));
  MRPT_SAVE_CONFIG_VAR_COMMENT(quadrature_points,
                               "[-] Gauss-Legendre nodes per edge (psi_integration = exact)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(prune_by_bounds,
                               "skip edges that provably cannot improve the optimum");
  MRPT_SAVE_CONFIG_VAR_COMMENT(keep_graph, "return the evaluated graph (CDirectedGraph)");
  MRPT_SAVE_CONFIG_VAR_COMMENT(relaxed_d_l, "[m] d_l of the distance relaxation");
  MRPT_SAVE_CONFIG_VAR_COMMENT(relaxed_d_u, "[m] d_u of the distance relaxation");
  MRPT_SAVE_CONFIG_VAR_COMMENT(relaxed_psi_floor, "[m] lattice psi floor for c_v in relaxed modes");
  MRPT_SAVE_CONFIG_VAR_COMMENT(corridor_margin,
                               "[m] certified phi lower bound of each corridor box");
  saveChoice(c, s, "search", search, kSearchNames, choiceList(kSearchNames));
  const std::string budget =
      time_budget == kAutoBudget ? std::string(kAutoWord) : std::to_string(time_budget);
  c.write(s, "time_budget", budget, mrpt::config::MRPT_SAVE_NAME_PADDING(),
          mrpt::config::MRPT_SAVE_VALUE_PADDING(),
          "[s] wall clock per preplan (bounded search); 0: none; auto: the pipeline's half "
          "replan period");
  MRPT_SAVE_CONFIG_VAR_COMMENT(work_budget,
                               "[-] deterministic work per preplan (bounded search); 0: none");
}

void PreplanOptions::validate(const std::string& section) const {
  const std::string& s = section;
  auto finite = [](double v) { return std::isfinite(v); };
  auto positive = [&](double v, const char* key) {
    requireOption(finite(v) && v > 0, s, key, v, "must be finite and > 0");
  };
  auto nonNegative = [&](double v, const char* key) {
    requireOption(finite(v) && v >= 0, s, key, v, "must be finite and >= 0");
  };
  requireOption(N >= 1 && N <= 100, s, "N", N, "must be in [1, 100]");
  positive(resolution, "resolution");
  positive(d_max, "d_max");
  requireOption(d_max <= 50 * resolution, s, "d_max", d_max, "must be <= 50 * resolution");
  positive(d_l, "d_l");
  requireOption(finite(d_u) && d_u > d_l, s, "d_u", d_u, "must be finite and > d_l");
  requireOption(finite(d_des) && d_des >= d_l && d_des <= d_u, s, "d_des", d_des,
                "must be in [d_l, d_u]");
  positive(r_safe, "r_safe");
  requireOption(finite(r_c) && r_c > 0 && r_c < r_safe, s, "r_c", r_c, "must be in (0, r_safe)");
  nonNegative(w_d, "w_d");
  nonNegative(w_v, "w_v");
  nonNegative(w_c, "w_c");
  nonNegative(w_recovery, "w_recovery");
  nonNegative(w_m, "w_m");
  nonNegative(motion_gate, "motion_gate");
  nonNegative(w_travel, "w_travel");
  nonNegative(travel_slack, "travel_slack");
  requireOption(finite(travel_turn) && travel_turn >= 0 && travel_turn <= M_PI + 1e-12, s,
                "travel_turn", mrpt::RAD2DEG(travel_turn), "must be in [0, 180 deg]");
  positive(visibility_length, "visibility_length");
  const double half_pi = 0.5 * M_PI + 1e-12;
  requireOption(finite(elevation_min) && elevation_min >= -half_pi, s, "elevation_min",
                mrpt::RAD2DEG(elevation_min), "must be >= -90 deg");
  requireOption(finite(elevation_max) && elevation_max > elevation_min && elevation_max <= half_pi,
                s, "elevation_max", mrpt::RAD2DEG(elevation_max),
                "must be in (elevation_min, 90 deg]");
  requireOption(finite(visibility_threshold), s, "visibility_threshold", visibility_threshold,
                "must be finite");
  requireOption(finite(min_altitude), s, "min_altitude", min_altitude, "must be finite");
  requireOption(finite(max_altitude) && max_altitude > min_altitude, s, "max_altitude",
                max_altitude, "must be finite and > min_altitude");
  requireOption(quadrature_points >= 1 && quadrature_points <= 16, s, "quadrature_points",
                quadrature_points, "must be in [1, 16]");
  requireOption(finite(relaxed_d_l) && relaxed_d_l > 0 && relaxed_d_l <= d_l, s, "relaxed_d_l",
                relaxed_d_l, "must be in (0, d_l]");
  requireOption(finite(relaxed_d_u) && relaxed_d_u >= d_u, s, "relaxed_d_u", relaxed_d_u,
                "must be finite and >= d_u");
  // The lattice spans the targets +- relaxed_d_u at `resolution`. 64 cells keep it bounded and
  // admit the shipped relaxed_d_u = 6 m at the paper's indoor grid of 0.1 m.
  requireOption(relaxed_d_u <= 64 * resolution, s, "relaxed_d_u", relaxed_d_u,
                "must be <= 64 * resolution (the candidate lattice's half-width in cells)");
  positive(relaxed_psi_floor, "relaxed_psi_floor");
  nonNegative(corridor_margin, "corridor_margin");
  requireOption(corridor_margin < r_safe, s, "corridor_margin", corridor_margin,
                "must be < r_safe");
  requireOption(time_budget == kAutoBudget || (finite(time_budget) && time_budget >= 0), s,
                "time_budget", time_budget, "must be auto or finite and >= 0");
  requireOption(work_budget >= 0, s, "work_budget", work_budget, "must be >= 0");
}

}  // namespace cinechaser
