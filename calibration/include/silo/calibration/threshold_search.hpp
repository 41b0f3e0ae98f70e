// Locating where the yes/no outcome of an expensive experiment switches, for outcomes that are
// monotone in one parameter: the outlet width below which a hopper arches (the paper's outlet
// reduction for b_min, Table 2), or the cohesion energy density above which a given outlet
// arches (the inverse problem: which k gives b_min/b = 0.73).
//
// k-section: every round places `points_per_round` interior points in each open bracket, evenly
// spaced in x or in ln x, and evaluates all of them (of all brackets) in one batch, so that a
// caller with p parallel workers shrinks each bracket by (p + 1) per round. A DEM outcome is a
// random draw near the threshold (it depends on the fill), so monotonicity is not assumed: the new
// bracket is the first switch of the outcome seen from the bracket's "no" end, and any point on
// the far side of it that disagrees is counted as a non-monotone observation.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace silo::calibration {

/// One threshold to refine: the outcome is `true` on the `true_above` side of the threshold, and
/// the caller has already seen it be false at one end and true at the other.
struct ThresholdBracket {
  double low = 0, high = 0;  ///< current bracket, low < high [unit of x]
  bool true_above = true;    ///< outcome true for x >= threshold (else for x < threshold)
  std::vector<std::pair<double, bool>> points;  ///< every evaluation (x, outcome), in order made
  int non_monotone = 0;  ///< evaluations that contradicted a monotone outcome
  /// The estimate: the bracket's midpoint (geometric on a log scale) [unit of x].
  double Estimate(bool log_scale) const;
};

struct ThresholdSearchOptions {
  int rounds = 4;            ///< refinement rounds (>= 0)
  int points_per_round = 1;  ///< interior points per bracket and round (1: bisection)
  bool log_scale = false;    ///< space points evenly in ln x (x > 0)
  bool IsValid(std::string* error) const;
};

/// Evaluates a batch of (bracket index, x) and returns the outcome of each, in the same order.
using BatchOutcome =
    std::function<std::vector<bool>(const std::vector<std::pair<std::size_t, double>>&)>;

/// The interior points one round places in [low, high].
std::vector<double> InteriorPoints(double low, double high, const ThresholdSearchOptions& options);

/// Refines every bracket for options.rounds rounds, evaluating each round as one batch.
/// Throws CalibrationError for invalid options, an empty or inverted bracket, or a batch of the
/// wrong size.
void RefineThresholds(std::vector<ThresholdBracket>& brackets,
                      const ThresholdSearchOptions& options, const BatchOutcome& evaluate);

}  // namespace silo::calibration
