// Finding the DEM cohesion energy density k (the paper's Eq. 6) that reproduces a target outflow:
// the target is given as TOMAS quantities (t76, b_min, v_st) from a fit of a measured curve, and/or
// as mass flows (the steady mass flow, or the bulk discharge rate of discharge_rate.hpp, which
// is the quantity that responds smoothly to k in a small hopper: see the study
// studies/calibration/small_cohesion.toml). Each DEM run is expensive, so the runs go through a
// cache with a hard budget.
//
// Noise. A DEM run at k depends on its random fill; a CohesionRunner may average several fill
// seeds (replicates) and report each quantity's standard error of the mean. The mismatch weighs
// every quantity by the combined uncertainty sqrt(sigma_target^2 + stderr_run^2), so run-to-run
// scatter is not mistaken for a cohesion effect.
//
// Two strategies, to be compared (issue 6):
//  - surrogate: DEM runs at a few k (log-spaced), each reduced to its quantities; a smooth model
//    q(log k) per quantity (weighted least-squares polynomial of degree <= 2, weights 1/stderr^2);
//    a Ceres fit of log k through the surrogate, with the standard error of k from the target's
//    and the surrogate's uncertainties; one DEM run at the fitted k to check. While the check
//    misses and the budget allows, the check run joins the data and the surrogate is refitted
//    locally (quadratic through the three runs nearest the estimate).
//  - direct: DEM in the loop, derivative-free: Brent's minimisation (GSL) of the mismatch over
//    log k, from a bracket found by a coarse scan.
// The mismatch is sum_q ((q(k) - q_target)/sigma_q)^2 over the quantities the target gives.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "silo/calibration/tomas_fit.hpp"

namespace silo::calibration {

/// What the DEM yields at cohesion energy density k: means over `replicates` fill seeds, each
/// with its standard error of the mean (0 for a single run).
struct CohesionRunResult {
  double k = 0;               ///< cohesion energy density [J/m^3]
  bool arched = false;        ///< every replicate arched (then only b_min = b is meaningful)
  int replicates = 1;         ///< DEM runs averaged
  int arched_replicates = 0;  ///< of which arched
  double t76 = 0;             ///< fitted t76 [s]
  double b_min = 0;           ///< fitted b_min [m]
  double v_st = 0;            ///< stationary outlet velocity [m/s]
  double mass_flow = 0;       ///< steady mass flow of the stationary window [kg/s] (0: none)
  double mass_flow_bulk = 0;  ///< bulk discharge rate (discharge_rate.hpp) [kg/s]
  double t76_stderr = 0, b_min_stderr = 0, v_st_stderr = 0;  ///< [s], [m], [m/s]
  double mass_flow_stderr = 0, mass_flow_bulk_stderr = 0;    ///< [kg/s]
};

/// The expensive model: DEM run(s) at k, reduced to the quantities.
using CohesionRunner = std::function<CohesionRunResult(double k)>;

/// Target values with the uncertainty used to weight each; absent quantities are not matched.
struct CohesionTarget {
  std::optional<double> t76, b_min, v_st, mass_flow, mass_flow_bulk;  ///< [s], [m], [m/s], [kg/s]
  double t76_sigma = 0, b_min_sigma = 0, v_st_sigma = 0, mass_flow_sigma = 0;  ///< same units
  double mass_flow_bulk_sigma = 0;                                             ///< [kg/s]
  /// Replicate curves the target values average (0: not replicates, e.g. a quantity given
  /// directly). With curves >= 1 the fits widen each sigma to at least the DEM's own per-run
  /// scatter / sqrt(curves) (WidenedBy), since a target made of few curves scatters at least as
  /// much as the same number of DEM runs, and its own standard error from two or three curves is
  /// unreliable.
  int curves = 0;
  bool IsValid(std::string* error) const;
  /// This target with sigma_q = max(sigma_q, median per-run scatter of `runs` / sqrt(curves)).
  CohesionTarget WidenedBy(const std::vector<CohesionRunResult>& runs) const;
  /// Weighted squared mismatch of a run, with sigma_q^2 = target sigma^2 + run stderr^2 [-].
  double Mismatch(const CohesionRunResult& run) const;
};

/// One matchable quantity: its name (as in study files and JSON) and where it lives.
struct CohesionQuantity {
  const char* name;
  double CohesionRunResult::*value;
  double CohesionRunResult::*stderr_of_mean;
  std::optional<double> CohesionTarget::*target;
  double CohesionTarget::*sigma;
  bool defined_when_arched;  ///< false: an arched run has no value (averaged over flowing runs)
};
/// t76, b_min, v_st, mass_flow, mass_flow_bulk, in that order.
const std::array<CohesionQuantity, 5>& CohesionQuantities();

/// Mean and standard error of the mean of replicate runs at the same k. TOMAS quantities are
/// averaged over the replicates that flowed (an arched run has no t76); mass flows over all.
/// Throws CalibrationError for an empty list or differing k.
CohesionRunResult AverageReplicates(const std::vector<CohesionRunResult>& runs);

struct CohesionFitOptions {
  double k_min = 0.1e6;  ///< search range [J/m^3], k_min > 0
  double k_max = 5.0e6;
  int surrogate_points = 4;     ///< initial k evaluations of the surrogate (>= 2)
  int max_runs = 12;            ///< hard budget of k evaluations per fit (each may be replicated)
  double k_tolerance = 0.01;    ///< relative tolerance on k for the direct search [-]
  double check_mismatch = 1.0;  ///< surrogate: accept when the check run's mismatch is below [-]
  /// Replace each replicated evaluation's standard error by the per-run scatter pooled over all
  /// evaluations / sqrt(replicates) (CachedCohesionRunner).
  bool pool_replicate_scatter = true;
  bool IsValid(std::string* error) const;
};

struct CohesionFitResult {
  std::string strategy;  ///< "surrogate" or "direct"
  double k = 0;          ///< fitted cohesion energy density [J/m^3]
  /// Uncertainty of k. Surrogate: the inverse-prediction (calibration) interval, the connected set
  /// of k around the estimate where D(k) = sum_q (s_q(k) - q_target)^2 / (sigma_q^2 + var s_q(k))
  /// stays below D(k_hat) + z^2 (z = 1, 2), which accounts for the surrogate's own uncertainty,
  /// including that of its slope. Direct: the range of evaluated k whose mismatch is within z^2
  /// of the best (each mismatch carries its run's noise, so a curvature estimate would be
  /// noise-driven). Intervals lie in [k_min, k_max]; the flag says when one reaches the end of
  /// the range (surrogate) or of the evaluated points (direct): k is not bounded on that side.
  double log_k_stderr = 0;  ///< half the width of the 1-sigma interval in ln k
  std::array<double, 2> k_interval_1sigma{0, 0};  ///< [J/m^3]
  std::array<double, 2> k_interval_2sigma{0, 0};  ///< [J/m^3]
  bool interval_reaches_range_end = false;
  double mismatch = 0;                  ///< of the DEM run at k [-]
  CohesionRunResult final_run;          ///< the DEM run at the fitted k
  int dem_runs = 0;                     ///< distinct k evaluations used
  std::vector<CohesionRunResult> runs;  ///< every evaluation, in the order made
  bool within_budget = true;
  std::string note;  ///< how the search ended
};

/// Caches runs by k and enforces the budget; throws CalibrationError when the budget is spent.
/// With `pool`, the standard errors of replicated evaluations are the pooled per-run scatter of
/// all evaluations so far / sqrt(replicates), updated after every new run.
class CachedCohesionRunner {
 public:
  CachedCohesionRunner(CohesionRunner runner, int budget, bool pool = true)
      : runner_(std::move(runner)), budget_(budget), pool_(pool) {}
  const CohesionRunResult& Run(double k);
  int runs() const { return static_cast<int>(order_.size()); }
  int remaining() const { return budget_ - runs(); }
  std::vector<CohesionRunResult> History() const;

 private:
  void PoolScatter();

  CohesionRunner runner_;
  int budget_;
  bool pool_;
  std::map<double, CohesionRunResult> raw_;    // as the runner returned them
  std::map<double, CohesionRunResult> cache_;  // with pooled standard errors
  std::vector<double> order_;
};

CohesionFitResult FitCohesionSurrogate(const CohesionRunner& runner, const CohesionTarget& target,
                                       const CohesionFitOptions& options = {});
CohesionFitResult FitCohesionDirect(const CohesionRunner& runner, const CohesionTarget& target,
                                    const CohesionFitOptions& options = {});

}  // namespace silo::calibration
