// Where to run next when a yes/no outcome is a random event of a replicate (a fill seed) and its
// probability falls with one positive variable x (issue 33): the outlet b' of a reduction, or
// 1/k of a calibration at a fixed outlet. Each round asks, for every x tried, how many more
// replicates to run there and which new x to add:
// - where the verdicts at an x are mixed, `seeds` more replicates, up to `max_seeds` (adaptive);
// - while every replicate agrees everywhere (no fitted curve, or a separated one): `points` new x
//   evenly in ln x inside the gap between the largest x at which all arched and the smallest at
//   which none did (a k-section, as calibration/threshold_search.hpp does for single runs). While
//   nothing arched everywhere and the x tried so far spread (a start around a guess), steps of
//   that spread below the smallest (a doubling bracket); with a single x tried, the smallest x
//   allowed;
// - once P(arch | ln x) is fitted (arching_probability.hpp): the x where P = j/(points+1),
//   j = 1..points, where the curve is least known; a point that lands on an x that already has
//   max_seeds replicates moves to the next of b50 and the ends of its interval. While the
//   interval is open (mixed verdicts at one x only), one step of the spread of the x tried (at
//   least 0.1 in ln x) below and above them instead: the open ends lie far out (a study of the
//   b/d = 40 floor went from mixed verdicts at 1.0 mm to 8 seeds at 7.6 mm, 11,000 spheres each).
// A new x closer than `same_x` in ln x to one tried is that x (its replicates continue).
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "silo/calibration/arching_probability.hpp"

namespace silo::calibration {

/// Replicates run at each x and how many of them arched: x -> (runs, arches).
using ReplicateTally = std::map<double, std::pair<int, int>>;

struct ReplicateDesignOptions {
  int seeds = 4;         ///< replicates per new x, and per adaptive addition [-]
  int max_seeds = 4;     ///< most replicates at one x [-]
  int points = 2;        ///< new x per round [-]
  double min_x = 0;      ///< smallest x allowed (> 0)
  double max_x = 0;      ///< largest x allowed (> min_x): assumed not to arch until tried
  double same_x = 0.02;  ///< [-] in ln x
};

/// One planned x: run replicates first .. first + count - 1 there.
struct PlannedRuns {
  double x = 0;
  int first = 0, count = 0;
};

/// The gap (largest x where every replicate arched, smallest where none did; max_x if none yet).
std::pair<double, double> ReplicateGap(const ReplicateTally& tally, double max_x);

/// The next round (see the header comment); empty when nothing is left to run.
std::vector<PlannedRuns> PlanReplicateRound(const ReplicateTally& tally, const ArchingCurve& curve,
                                            const ReplicateDesignOptions& options);

/// `count` replicates at x, snapped to a tried x within same_x (capped at max_seeds there).
PlannedRuns PlanAt(const ReplicateTally& tally, double x, int count,
                   const ReplicateDesignOptions& options, bool snap = true);

}  // namespace silo::calibration
