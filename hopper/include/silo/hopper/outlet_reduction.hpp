// The paper's outlet reduction for b_min (Table 2): the outlet is reduced at constant half-angle
// until the hopper no longer discharges. A run at a reduced outlet b' "arches" if the no-flow
// criterion fired (mean axial velocity below no_flow_velocity for no_flow_hold), or if less than
// 10 % of its fill left within max_time (a trickle through a jammed outlet is not a discharge).
//
// Modelling only what the answer needs: whether an outlet b' arches depends on the bulk near that
// outlet. In a converging hopper the stresses there follow the radial stress field and hardly
// depend on the head above a couple of outlet widths (Jenike; Nedderman ch. 5), so a run at b' may
// be filled only to fill_height_factor x b' above the outlet instead of the whole cone. Such a
// short-fill run stops once half of its fill has left (it flows) or on the no-flow criterion.
// The study file states the factor; `silo study` of studies/bmin_fill_check.toml measures that the
// short-fill bracket equals the full-fill one (docs/scenes.md).
//
// The search is a k-section (calibration/threshold_search.hpp) in b or in ln b: each round
// evaluates points_per_round outlets at once (one per parallel job), optionally starting from the
// previous, less cohesive case's arching outlet (b_min grows with k).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "silo/core/input_table.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

struct BminSpec {
  std::vector<std::string> cases;
  double lower_fraction = 0.05;  ///< smallest outlet tried, fraction of the case's outlet [-]
  int iterations = 4;            ///< refinement rounds after the bracket
  double no_flow_hold = 0.05;    ///< [s] (paper: 10 s)
  double max_time = 0.15;        ///< [s] per run
  double fill_height_factor =
      0;                   ///< > 0: fill to this x b' above the outlet; 0: the case's fill [-]
  bool log_scale = false;  ///< bisect on ln b instead of b
  bool seed_from_previous =
      false;                 ///< start each case's bracket at the previous case's arching outlet
  int points_per_round = 0;  ///< outlets per round; 0: the study's jobs
};

/// Reads a [bmin]-like table (keys as the members; `scale` = "linear" | "log"); `cases` only if
/// `with_cases`. Rules are checked with the file and line.
BminSpec ReadBminSpec(const InputTable& t, bool with_cases);

/// The scene of one reduction run at outlet b' (same cone top and half-angle, the spec's fill rule,
/// discharge settings and no outputs beyond the time series).
HopperScene OutletReductionScene(const HopperScene& scene, double outlet, const BminSpec& spec);

/// The arching verdict of a finished run folder (see the header comment).
bool ArchedInRun(const std::string& run_dir);

struct BminResult {
  std::string name;
  double outlet_diameter = 0;          ///< the case's outlet b [m]
  double flows_at = 0, arches_at = 0;  ///< bracket [m]: smallest flowing, largest arching
  double b_min_over_b = 0, bracket_low = 0, bracket_high = 0;  ///< [-]
  std::vector<std::pair<double, bool>> runs;                   ///< (outlet [m], arched)
  int non_monotone = 0;  ///< outcomes that contradicted a monotone b_min
  std::string note;
};

/// Runs a batch of scenes and tells, for each, whether it arched (in order).
using ArchingBatch = std::function<std::vector<bool>(const std::vector<HopperScene>&)>;

/// One case of an outlet reduction: its scene at the full outlet, and what is already known there.
struct ReductionCase {
  std::string name;
  HopperScene scene;
  std::optional<bool>
      arches_at_full;         ///< known outcome at the full outlet (e.g. its discharge run)
  std::string known_because;  ///< where that outcome comes from (for the note)
  /// Asked only if the outcome at the full outlet decides the result and arches_at_full is empty
  /// (e.g. it waits for a discharge running in parallel); returns the outcome and why, or nullopt
  /// (then the full outlet is run).
  std::function<std::optional<std::pair<bool, std::string>>()> full_outcome;
};

/// Outlet reduction of several cases at once (rounds batched across cases), or case by case when
/// spec.seed_from_previous: then the cases must be in order of increasing cohesion, and each case
/// first tests the previous case's flowing outlet; if it still flows there, the previous bracket
/// holds (its arching end does by monotonicity) at the cost of one run; if not, the bracket above
/// it is refined to the same relative width as the first case's. The full outlet is assumed to
/// flow while searching and is checked only if the bracket ends there (every outlet tried
/// arched): then its known outcome, or a run, decides between that bracket and b_min/b >= 1.
std::vector<BminResult> ReduceOutlets(const std::vector<ReductionCase>& cases, const BminSpec& spec,
                                      int points_per_round, const ArchingBatch& run);

}  // namespace silo::hopper
