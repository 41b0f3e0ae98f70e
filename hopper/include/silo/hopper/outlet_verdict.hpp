// What one outlet-reduction run says (issue 33): it arched, it flowed, or it is undecided at the
// end of the observation window, and the rule, named in the study file, that turns an undecided
// run into a verdict.
//
//   arched     the paper's no-flow criterion fired: the mean axial velocity of the particles
//              stayed below no_flow_velocity for no_flow_hold (while the hopper still held at
//              least empty_fraction of its fill);
//   flowed     the run's end criterion: the fraction of the fill still in the hopper fell below
//              empty_fraction (0.5 for a short-fill reduction run: half the fill left);
//   undecided  neither by the window (max_time). Such a run is continued up to the cap: a
//              reduction run is made with max_time = cap, so a run that arches or flows before
//              the window ends there, and one still undecided at the window simply goes on (the
//              same run, bit for bit, as resuming it from a checkpoint at the window).
//
// Every verdict is replayed from the run's time series (timeseries.csv: t, v_mean_axial,
// particles_left, discharged_mass) sample by sample, as the run checks its end (hopper_run.cpp,
// DischargeMeasurement::EndCondition), except that on the window's last sample an arch, then an
// emptied half, counts before the window's end (the run checks max_time first but records the
// arch in summary.json's `arched`: a run that arched on its last sample arched). So one run made
// with the longest hold and the longest cap gives the verdict for every shorter hold and window
// too: the hold-time and cap table of docs/scenes.md costs no extra runs. ReplayVerdict with the
// run's own settings gives the run's own outcome (checked against its summary.json by the
// reduction: `arched` there is an arch here, and a run that ended "hopper empty" flowed).
//
// Undecided rules (`undecided` in [bmin]):
//   "fraction"  arched if less than undecided_fraction of the fill left by the cap (the rule of
//               the single-run reduction before issue 33: a trickle through a jammed outlet is
//               not a discharge);
//   "rate"      arched if the mass flow over the last quarter of the cap is below undecided_rate
//               x the mass flow over its first quarter (the flow is dying out);
//   "flowed"    every undecided run counts as flowed (no arch was seen).
// The rate model of the probability fit (calibration/arching_probability.hpp) needs no rule: an
// undecided run is a censored observation of the grains that passed.
#pragma once

#include <string>

#include "silo/hopper/scene.hpp"

namespace silo::hopper {

enum class RunOutcome { kArched, kFlowed, kUndecided };
std::string OutcomeName(RunOutcome outcome);  ///< "arched" | "flowed" | "undecided"

enum class UndecidedRule { kFraction, kRate, kFlowed };
UndecidedRule UndecidedRuleNamed(const std::string& name);  ///< throws InvalidParameters
std::string UndecidedRuleName(UndecidedRule rule);

struct VerdictRule {
  double window = 0.15;            ///< [s] after the opening: the outcome is read at this time
  double no_flow_hold = 0.05;      ///< [s] the no-flow criterion's hold
  double no_flow_velocity = 1e-3;  ///< [m/s] the no-flow criterion's velocity
  double empty_fraction = 0.5;     ///< [-] flowed once less than this fraction of the fill is left
  UndecidedRule undecided = UndecidedRule::kFraction;
  double undecided_fraction = 0.1;  ///< [-] "fraction": arched below this fraction of the fill out
  double undecided_rate = 0.1;      ///< [-] "rate": late / early mass flow below which it arched
  std::string Describe() const;     ///< the rule in words, for study.json and the report
};

struct RunVerdict {
  RunOutcome outcome = RunOutcome::kUndecided;  ///< what the run did by the window
  bool arched = false;                          ///< the verdict, after the undecided rule
  double time = 0;                 ///< [s] after the opening when decided (the window if not)
  double grains = 0;               ///< grains that left the outlet by then [-]
  double discharged_fraction = 0;  ///< of the fill's mass, by then [-]
};

/// The verdict of the finished run in `run_dir` (made from `scene`) under `rule`. The rule's
/// window and hold must not exceed the scene's max_time and no_flow_hold, nor its empty_fraction
/// differ (the run stopped there: later times are not in its series); throws InvalidParameters
/// otherwise, and InputError for a damaged time series.
RunVerdict ReplayVerdict(const std::string& run_dir, const HopperScene& scene,
                         const VerdictRule& rule);

}  // namespace silo::hopper
