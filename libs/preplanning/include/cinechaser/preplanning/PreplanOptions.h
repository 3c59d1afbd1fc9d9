#pragma once
#include <cinechaser/core/Options.h>

#include <string>

namespace cinechaser {

/// Options of the preplanner (paper §IV, Table II defaults), INI section [preplanner].
class PreplanOptions : public StageOptions {
 public:
  /// Cost of the search (INI `cost`: paper | reference_code | footage).
  enum class CostVariant { kPaper, kReferenceCode, kFootage };
  /// How c_v integrates psi along an edge (INI: field | exact).
  enum class PsiIntegration { kField, kExact };
  /// What the footage motion term charges (INI `motion`: relative | lateral).
  enum class MotionTerm { kRelative, kLateral };
  /// How the footage motion term weighs the step it charges (INI `motion_norm`: squared |
  /// length).
  enum class MotionNorm { kSquared, kLength };
  /// What the footage visibility term divides w_v by (INI `visibility_term`: mean | integral).
  enum class VisibilityTerm { kMean, kIntegral };
  /// Search of the layered graph (INI `search`: bounded | exhaustive).
  enum class Search { kBounded, kExhaustive };
  /// time_budget value meaning "the caller's default" (INI `auto`): the pipeline gives half its
  /// replan period, a preplan called alone has no wall-clock budget.
  static constexpr double kAutoBudget = -1.0;

  int N = 4;                ///< [-] number of layers (the pipeline asks the predictor for N points)
  double resolution = 0.4;  ///< [m] spacing of the candidate lattice (world-anchored: points at
                            ///< resolution * integers)
  double d_des = 2.5;       ///< [m] desired tracking distance (eq. 5 tracking term)
  double d_max = 2.0;       ///< [m] longest edge ||v_{k-1} - v_k||
  double d_l = 1.0;         ///< [m] smallest distance of a candidate to its predicted target
  double d_u = 4.0;         ///< [m] largest distance of a candidate to its predicted target
  double r_safe = 0.3;      ///< [m] clearance phi every candidate and every graph edge must keep
  double r_c = 0.2;         ///< [m] corridor half-width (< r_safe)
  double w_d = 5.5;         ///< [-] weight of the tracking-distance term (eq. 5)
  double w_v = 1.0;         ///< [-] weight of the visibility term c_v (eq. 5-6)
  double elevation_min = 0.3490658503988659;  ///< [rad] (INI: deg) smallest line-of-sight elevation
                                              ///< (chaser above target)
  double elevation_max = 1.2217304763960306;  ///< [rad] (INI: deg) largest line-of-sight elevation
  double visibility_threshold = 0.0;          ///< [m] a candidate needs psi(x; target) > this
  double min_altitude = 0.5;                  ///< [m] lowest viewpoint z
  double max_altitude = 20.0;                 ///< [m] highest viewpoint z
  CostVariant cost = CostVariant::kFootage;   ///< paper: eq. (5)-(6); reference_code: mean psi and
                                              ///< unsquared step length; footage: eq. (5)-(6) plus
                                              ///< the camera's framing window along every edge,
                                              ///< the consistency and the recovery terms
  double w_c = 2.0;  ///< [1/m^2] footage: weight of the consistency term w_c ||v_k - previous_k||^2
  VisibilityTerm visibility_term =
      VisibilityTerm::kIntegral;   ///< footage: integral: c_v of eq. (6), the psi integrals along
                                   ///< the edge (a longer edge pays less, so the cheapest step is
                                   ///< cbrt(w_v / (2 psi)) whatever the target does); mean: the
                                   ///< means of psi along the edge (the step length is paid by
                                   ///< ||Delta||^2 alone)
  double visibility_length = 1.0;  ///< [m] footage, visibility_term = mean: c_v = w_v /
                                   ///< (visibility_length sqrt(mean psi_{k-1} mean psi_k)), the
                                   ///< integral term of an edge this long
  double w_m = 0.0;  ///< [1/m^2] footage: weight of the motion term w_m w_v ||(v_k - v_{k-1}) -
                     ///< (x^_{p,k} - x^_{p,k-1})||^2 (the chaser's step relative to the target's,
                     ///< scaled with w_v so that it keeps its balance with the visibility term)
  MotionTerm motion = MotionTerm::kRelative;  ///< relative: the whole relative step; lateral:
                                              ///< only its part across the line of sight (the
                                              ///< swing around the target)
  MotionNorm motion_norm =
      MotionNorm::kSquared;   ///< squared: w_m w_v ||r||^2 (w_m in 1/m^2); length: w_m w_v ||r||
                              ///< (w_m in 1/m), the metres flown relative to the target, so a
                              ///< slow swing spread over the layers pays as much as a quick one
  double motion_gate = 0.0;   ///< [m] footage, w_m > 0: an edge whose head psi exceeds its
                              ///< tail's by delta pays max(0, 1 - delta / motion_gate) of the
                              ///< motion term (a swing that buys psi pays less, one that buys
                              ///< motion_gate or more nothing); 0: no gate
  double w_travel = 0.0;      ///< [1/m] footage: weight of the travel term w_travel max(0,
                              ///< ||v_k - v_{k-1}|| - (1 + travel_slack) ||x^_{p,k} -
                              ///< x^_{p,k-1}||), the chaser's step beyond the target's own
                              ///< (a swing round the outside of a turn); 0: off
  double travel_slack = 0.0;  ///< [-] footage, w_travel > 0: the share of the target's step the
                              ///< chaser may fly beyond it unpaid
  double travel_turn = 0.5235987755982988;  ///< [rad] (INI: deg) footage, w_travel > 0: the
                                            ///< term acts only in a preplan where the target
                                            ///< turns by this or more (largest angle between two
                                            ///< of its steps: the forecast's, and the observed
                                            ///< one from PreplanInput::target_past); 0: always
  double w_recovery =
      20.0;  ///< [1/rad^2] footage, recovering: weight of the framing term w_r (e_k)^2, e_k the
             ///< depression of x^_{p,k} from v_k minus the desired one
  PsiIntegration psi_integration =
      PsiIntegration::kField;  ///< field: exact integral of the trilinear psi field on the lattice;
                               ///< exact: Gauss-Legendre of exact psi
  int quadrature_points = 5;   ///< [-] Gauss-Legendre nodes per edge for psi_integration = exact
  bool prune_by_bounds =
      true;                ///< skip edges whose proven cost lower bound cannot improve the optimum
  bool keep_graph = true;  ///< fill PreplanResult::graph with the evaluated admissible edges
  double relaxed_d_l = 0.5;  ///< [m] d_l used by the distance relaxation
  double relaxed_d_u = 6.0;  ///< [m] d_u used by the distance relaxation
  double relaxed_psi_floor =
      0.05;  ///< [m] in relaxed modes lattice psi is clamped from below to this for c_v
  double corridor_margin =
      0.0;  ///< [m] phi lower bound each corridor box must be certified to keep
  Search search = Search::kBounded;  ///< bounded: incumbent by a greedy dive, candidates and
                                     ///< pairs pruned by proven bounds against it, anytime;
                                     ///< exhaustive: the forward DP over every candidate
  double time_budget = kAutoBudget;  ///< [s] wall clock of one preplan (search = bounded):
                                     ///< the best path found in time, with its proven gap;
                                     ///< 0: none; kAutoBudget (INI auto): the caller's default
  int work_budget = 0;  ///< [-] deterministic budget (search = bounded): visibility() calls +
                        ///< edges evaluated + lattice points tested; 0: none

  /// The wall-clock budget in force [s] given the caller's default for `auto` (0: none).
  double budgetSeconds(double auto_default) const {
    return time_budget == kAutoBudget ? auto_default : time_budget;
  }

  void loadFromConfigFile(const mrpt::config::CConfigFileBase& cfg,
                          const std::string& section) override;
  void saveToConfigFile(mrpt::config::CConfigFileBase& cfg,
                        const std::string& section) const override;
  void validate(const std::string& section) const override;
};

/// INI spelling of a cost variant: "paper", "reference_code" or "footage".
const char* toString(PreplanOptions::CostVariant variant);
/// INI spelling of a motion term: "relative" or "lateral".
const char* toString(PreplanOptions::MotionTerm motion);
/// INI spelling of a motion norm: "squared" or "length".
const char* toString(PreplanOptions::MotionNorm norm);
/// INI spelling of a visibility term: "mean" or "integral".
const char* toString(PreplanOptions::VisibilityTerm term);
/// INI spelling of a psi integration: "field" or "exact".
const char* toString(PreplanOptions::PsiIntegration integration);
/// INI spelling of a search: "bounded" or "exhaustive".
const char* toString(PreplanOptions::Search search);

}  // namespace cinechaser
