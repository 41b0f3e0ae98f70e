// Calibrating the cohesion energy density k to an outlet-reduction result: the k at which the
// minimum outlet found by reducing the outlet (the paper's Table 2 procedure) is a target
// fraction of b, e.g. b_min/b = 0.73 for the paper's k3.
//
// Since b_min(k) grows with k, "b_min(k) = f b" is the same statement as "an outlet of f b starts
// arching at k": the inverse problem needs no nested bisection over outlets, only a search in k at
// the fixed outlet f b (ThresholdSearch on ln k). The target's uncertainty (f +- h, e.g. the
// bracket of an outlet reduction, or the resolution the study can verify) maps to an interval of k
// through the thresholds at (f - h) b and (f + h) b: b_min(k)/b lies in [f - h, f + h] exactly for
// k between the threshold k at (f - h) b and the one at (f + h) b. The interval reported is the
// outer ends of those two brackets, so it holds the DEM's resolution as well as the target's.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "silo/calibration/threshold_search.hpp"

namespace silo::calibration {

struct ArchingTarget {
  double b_min_over_b = 0.73;  ///< target b_min/b [-], in (0, 1)
  double halfwidth = 0.0;      ///< its uncertainty [-]: the interval is b_min/b +- halfwidth
  bool IsValid(std::string* error) const;
};

struct ArchingCohesionOptions {
  double k_min = 1e3;  ///< search range [J/m^3], 0 < k_min < k_max
  double k_max = 1e6;
  ThresholdSearchOptions search{4, 1, true};  ///< rounds, points per round, log scale (forced)
  bool IsValid(std::string* error) const;
};

/// One outcome: does the hopper arch with cohesion k at outlet fraction * b?
/// Evaluates a batch of (k [J/m^3], outlet fraction [-]) at once (the caller may run them in
/// parallel).
using ArchingOutcome =
    std::function<std::vector<bool>(const std::vector<std::pair<double, double>>&)>;

struct ArchingThreshold {
  double outlet_fraction = 0;  ///< [-]
  bool bracketed = false;      ///< false: arched already at k_min, or still flowed at k_max
  std::string note;            ///< why not bracketed
  ThresholdBracket bracket;    ///< in k [J/m^3]: flows at low, arches at high
};

struct ArchingCohesionResult {
  double k = 0;                  ///< estimate: geometric midpoint at the target outlet [J/m^3]
  double k_low = 0, k_high = 0;  ///< interval [J/m^3] (see the header comment)
  bool interval_reaches_range_end = false;
  std::vector<ArchingThreshold> thresholds;  ///< at f - h, f, f + h (one if h = 0)
  int dem_runs = 0;                          ///< outcomes evaluated
  int non_monotone = 0;                      ///< outcomes that contradicted monotonicity in k
  std::string note;
};

/// Finds k for the target. Throws CalibrationError for invalid options or target, or when the
/// target outlet cannot be bracketed in [k_min, k_max] (the message says on which side).
ArchingCohesionResult CalibrateCohesionToArching(const ArchingTarget& target,
                                                 const ArchingCohesionOptions& options,
                                                 const ArchingOutcome& arches);

}  // namespace silo::calibration
