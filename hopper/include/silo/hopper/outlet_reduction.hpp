// The paper's outlet reduction for b_min (Table 2): the outlet is reduced at constant half-angle
// until the hopper no longer discharges. Two procedures:
//
// - Single runs (no `seeds` in [bmin]; ReduceOutlets): one run per outlet, a k-section on the
//   outcome. A run "arches" if the no-flow criterion fired (mean axial velocity below
//   no_flow_velocity for no_flow_hold), or if less than 10 % of its fill left within max_time.
//   Near the threshold the outcome is a random event of the fill, so its bracket is the
//   resolution of the search, not an uncertainty (issue 33).
// - Replicate fills (`seeds = N`; ReduceOutletsWithSeeds, issue 33): every outlet tried is run with
//   N fill seeds (more where the verdicts are mixed, with `max_seeds`), each run's verdict is one
//   of outlet_verdict.hpp's (arched, flowed, undecided at the cap, and the named rule for the
//   last), and P(arch | ln b') is fitted by maximum likelihood
//   (calibration/arching_probability.hpp): b50 with its profile-likelihood interval, b10, b90.
//   Each round chooses the next outlets where the fitted curve is least known: at the outlets
//   where the arch probability is j/(P+1), j = 1..P, for P points per round (the k-section of
//   the gap between arching and flowing outlets while every seed agrees).
//
// Modelling only what the answer needs: whether an outlet b' arches depends on the bulk near that
// outlet. In a converging hopper the stresses there follow the radial stress field and hardly
// depend on the head above a couple of outlet widths (Jenike; Nedderman ch. 5), so a run at b' may
// be filled only to fill_height_factor x b' above the outlet instead of the whole cone. Such a
// short-fill run stops once half of its fill has left (it flows) or on the no-flow criterion.
// The study file states the factor. `silo study STUDY --check-fill CASE` reruns every outlet a
// single-run reduction evaluated with the case's full fill and says whether the outcomes agree;
// no such measurement is recorded for the shipped studies yet (an earlier version of this
// comment cited a studies/bmin_fill_check.toml and a table in docs/scenes.md that never existed),
// and the check does not cover replicate reductions.
//
// The search is a k-section (calibration/threshold_search.hpp) in b or in ln b: each round
// evaluates points_per_round outlets at once (one per parallel job), optionally starting from the
// previous, less cohesive case's arching outlet (b_min grows with k).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "silo/calibration/arching_probability.hpp"
#include "silo/core/input_table.hpp"
#include "silo/hopper/outlet_verdict.hpp"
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
  // Replicate fills (issue 33); seeds = 0 keeps the single-run k-section.
  int seeds = 0;      ///< fill seeds per outlet tried [-]
  int max_seeds = 0;  ///< adaptive: up to this many where the verdicts are mixed (0: seeds)
  int max_runs = 0;   ///< per case: at most this many runs (0: no limit; the first round's count)
  calibration::ArchingModel model = calibration::ArchingModel::kLogistic;
  double confidence = 0.90;  ///< of the b50 interval [-]
  double exposure = 0;       ///< rate model: grains N* at which b50 is stated [-]
  double cap = 0;            ///< [s] runs go on up to this if undecided (0: max_time)
  UndecidedRule undecided = UndecidedRule::kFraction;
  double undecided_fraction = 0.1;  ///< [-] (outlet_verdict.hpp)
  double undecided_rate = 0.1;      ///< [-] (outlet_verdict.hpp)
  /// Verdicts replayed from the same runs for shorter holds and windows (docs/scenes.md): each
  /// must be <= no_flow_hold, resp. <= the cap [s].
  std::vector<double> replay_holds, replay_windows;
  /// The length of each run [s]: the cap, or max_time without one.
  double RunTime() const { return cap > 0 ? cap : max_time; }
};

/// Reads a [bmin]-like table (keys as the members; `scale` = "linear" | "log"); `cases` only if
/// `with_cases`. Rules are checked with the file and line.
BminSpec ReadBminSpec(const InputTable& t, bool with_cases);

/// The scene of one reduction run at outlet b' (same cone top and half-angle, the spec's fill rule,
/// discharge settings and no outputs beyond the time series); `replicate` > 0 adds to the fill
/// seed (replicate fills, named _s<seed>).
HopperScene OutletReductionScene(const HopperScene& scene, double outlet, const BminSpec& spec,
                                 int replicate = 0);

/// The smallest outlet a reduction of `scene` tries [m]: lower_fraction x b, at least 2.05
/// particle diameters (the smallest outlet a sphere passes freely).
double SmallestOutlet(const HopperScene& scene, const BminSpec& spec);

/// The verdict rule of a replicate reduction's runs of `scene` (the case's scene): window = the
/// cap, the spec's hold, the scene's no-flow velocity, half the short fill.
VerdictRule VerdictRuleOf(const HopperScene& scene, const BminSpec& spec);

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
  // Replicate fills only (ReduceOutletsWithSeeds):
  struct Outcome {
    double outlet = 0;                                ///< b' [m]
    std::uint64_t seed = 0;                           ///< the fill seed
    RunVerdict verdict;                               ///< under the reduction's rule
    RunOutcome at_max_time = RunOutcome::kUndecided;  ///< the outcome at max_time (before the cap)
    std::string run_dir;
    double particle_steps = 0;
  };
  std::vector<Outcome> outcomes;
  std::optional<calibration::ArchingCurve> probability;
  std::string verdict_rule;  ///< VerdictRule::Describe
  int seeds_min = 0, seeds_max = 0;
  double particle_steps = 0;  ///< of every run of the case
  /// b50 under other holds and windows, replayed from the same runs.
  struct Sensitivity {
    double hold = 0, window = 0;  ///< [s]
    calibration::ArchingCurve curve;
    int undecided = 0;  ///< runs undecided at that window
  };
  std::vector<Sensitivity> sensitivity;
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
  /// Replicate reductions: outlets tried first instead of the smallest [m] (e.g. where an earlier
  /// study found b50); empty: the smallest.
  std::vector<double> start_outlets;
  /// Replicate reductions: this case's seeds, max_seeds and max_runs (0: the spec's), e.g. fewer
  /// seeds for a case whose runs are large.
  int seeds = 0, max_seeds = 0, max_runs = 0;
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

/// Runs a batch of scenes and returns each one's finished run folder (in order).
using RunDirBatch = std::function<std::vector<std::string>(const std::vector<HopperScene>&)>;

/// Outlet reduction with replicate fills (spec.seeds > 0; see the header comment), all cases'
/// rounds in one batch. Each case starts at its smallest outlet (2.05 particle diameters or
/// lower_fraction b) and at an assumed flowing full outlet, which is run only if no outlet tried
/// flowed.
std::vector<BminResult> ReduceOutletsWithSeeds(const std::vector<ReductionCase>& cases,
                                               const BminSpec& spec, int points_per_round,
                                               const RunDirBatch& run);

}  // namespace silo::hopper
