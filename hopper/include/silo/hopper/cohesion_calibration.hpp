// The study of `silo calibrate cohesion` (target curves, docs/calibration.md): its file, the target
// built from replicate curves reduced like DEM runs, and the JSON of the results. Library code so
// that a test reaches it (issue 15: the command only parses flags and prints); the outlet-reduction
// target kind is hopper/arching_calibration.hpp.
//
// Study file (TOML, paths relative to it; unknown keys rejected):
//   scene = "../scenes/small_cohesive.toml"
//   strategy = "both"            # surrogate | direct | both
//   k_min = 0.1e6, k_max = 5e6   # [J/m^3] search range
//   surrogate_points = 4, max_runs = 12 (DEM runs: k evaluations x replicates), replicates = 1
//   k_tolerance, check_mismatch  # CohesionFitOptions
//   wall_cohesion_follows = true # the wall's k follows the particles' k
//   match = "t76,b_min,v_st"     # quantities matched (calibration::CohesionQuantities names)
//   relative_sigma_floor = 0.02  # smallest target sigma, relative [-]
//   target_porosity = 0.4        # outlet porosity for the TOMAS fit of a target curve [-]
//   bulk_lower = 0.2, bulk_upper = 0.7   # mass fractions of the bulk discharge rate [-]
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "silo/calibration/cohesion_fit.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

struct CohesionCalibrationStudy {
  std::string source;
  std::string scene_path;
  std::string strategy = "both";
  calibration::CohesionFitOptions fit;
  int max_dem_runs = 12;  ///< the file's max_runs: DEM runs, i.e. k evaluations x replicates
  int replicates = 1;
  bool wall_cohesion_follows = true;
  std::vector<std::string> match = {"t76", "b_min", "v_st"};
  double relative_sigma_floor = 0.02;         ///< [-]
  double target_porosity = 0.4;               ///< [-]
  double bulk_lower = 0.2, bulk_upper = 0.7;  ///< [-]

  bool Matches(const std::string& quantity) const;
  bool MatchesTomas() const;  ///< t76, b_min or v_st: the runs need a TOMAS fit
};

/// Throws InputError naming the file, the key and the rule.
CohesionCalibrationStudy ReadCohesionCalibrationStudy(const std::string& path);

/// One target quantity over replicate target curves: the mean; its sigma is the standard error of
/// the mean when there are several, never below the mean per-curve error / sqrt(n) nor below
/// `relative_floor` x |mean|.
struct TargetValue {
  double value = 0, sigma = 0;
  std::vector<double> per_curve;
};
TargetValue CombineReplicates(const std::vector<double>& values, const std::vector<double>& errors,
                              double relative_floor);

/// The target of a calibration: each curve (timeseries.csv format) reduced like a DEM run (TOMAS
/// fitted with the scene's fixed parameters at target_porosity; bulk discharge rate), combined
/// over the curves; `mass_flow` [kg/s] and `b_min` [m] given directly override. `json` receives
/// {quantity: {value, sigma, per_curve | given}}. Throws InputError when `match` asks for
/// mass_flow and none is given (a curve has no steady mass flow of its own).
calibration::CohesionTarget BuildCohesionTarget(const CohesionCalibrationStudy& study,
                                                const HopperScene& scene,
                                                const std::vector<std::string>& curves,
                                                std::optional<double> mass_flow,
                                                std::optional<double> b_min, std::string* json);

/// cohesion_fit.json's entry of one fit (k, intervals, mismatch, every run).
std::string CohesionFitJson(const calibration::CohesionFitResult& result, int replicates);

/// The study's strategies ("surrogate", "direct" or "both", in that order) against `target`, each
/// over DEM runs of `scene` at trial k (replicate seeds, cached in cache_dir by their inputs, so
/// the two strategies share runs). The runs are fitted with TOMAS when the study matches a TOMAS
/// quantity or `fit_tomas` is set (a b_min target).
std::vector<calibration::CohesionFitResult> CalibrateCohesion(
    const CohesionCalibrationStudy& study, const HopperScene& scene,
    const calibration::CohesionTarget& target, const std::string& cache_dir, int threads,
    bool fit_tomas);

}  // namespace silo::hopper
