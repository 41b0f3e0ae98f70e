// The DEM side of calibrating k to an outlet-reduction result (calibration/arching_cohesion.hpp):
// a calibration study file names the scene, the target b_min/b and the outlet-reduction rule of
// each run, and every (k, outlet) outcome is one cached DEM run (OutletReductionScene with the
// scene's cohesion set to k), run `jobs` at a time.
//
// Study file (TOML), paths relative to it:
//   target = "b_min_by_outlet_reduction"
//   scene = "../scenes/paper_k3_reduced.toml"
//   b_min_over_b = 0.73            # the paper's Table 2 value for k3
//   halfwidth = 0.03               # its uncertainty for the k interval [-]
//   k_min = "50 kJ/m^3"            # search range
//   k_max = "1 MJ/m^3"
//   rounds = 4                     # bisection rounds in ln k (per threshold)
//   jobs = 2                       # DEM runs at once
//   wall_cohesion_follows = true   # the same k for particle-wall contacts
//   [outlet_reduction]             # each run: the keys of a study's [bmin] (no `cases`)
//   fill_height_factor = 2.5
//   no_flow_hold = 0.05
//   max_time = 0.15
//   seeds = 4                      # replicate fills (issue 33): see below
//
// With `seeds` in [outlet_reduction] every k is run with that many fill seeds at the target
// outlet f b (seeds of its own: the j-th k tried gets replicates j max_seeds onwards, so that no
// two k share a fill) and P(arch | ln k) is fitted there by maximum likelihood (the outlet
// reduction's model, calibration/arching_probability.hpp, with x = 1/k so that P falls with x):
// k50, the k at which half the fills arch at f b, is the k whose b50 is f b (b50 grows with k). Its
// profile-likelihood interval is the set of k for which f b lies inside the b50 interval that
// these runs give: the seed scatter is in it. The next k are chosen where the curve is least
// known (calibration/replicate_design.hpp). halfwidth must then be 0.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "silo/calibration/arching_cohesion.hpp"
#include "silo/hopper/outlet_reduction.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

struct ArchingCalibrationStudy {
  std::string source;
  std::string scene_path;
  HopperScene scene;
  calibration::ArchingTarget target;
  calibration::ArchingCohesionOptions fit;
  BminSpec reduction;  ///< fill rule, no-flow hold, max_time of each run
  int jobs = 1;
  bool wall_cohesion_follows = true;
};

/// True if the calibration study file at `path` is of this kind (its `target` key says so).
bool IsArchingCalibrationStudy(const std::string& path);

ArchingCalibrationStudy ReadArchingCalibrationStudy(const std::string& path);

/// With replicate fills (study.reduction.seeds > 0): the fitted curve in k and every run.
struct ArchingSeedsResult {
  calibration::ArchingCurve curve;  ///< in x = 1/k [m^3/J]
  struct Run {
    double k = 0;  ///< [J/m^3]
    std::uint64_t seed = 0;
    RunVerdict verdict;
    std::string run_dir;
  };
  std::vector<Run> runs;
};

/// The replicate calibration over a batch runner (RunDirBatch: scenes -> finished run folders);
/// fills `result` (k = k50, the interval, dem_runs, note) and returns the runs and the curve.
ArchingSeedsResult CalibrateCohesionWithSeeds(const ArchingCalibrationStudy& study,
                                              const RunDirBatch& run,
                                              calibration::ArchingCohesionResult& result);

/// Runs the calibration; DEM runs are cached in runs_dir. With seeds, `seeds_result` (if given)
/// receives the runs and the curve.
calibration::ArchingCohesionResult CalibrateCohesionByOutletReduction(
    const ArchingCalibrationStudy& study, const std::string& runs_dir, int threads, bool progress,
    ArchingSeedsResult* seeds_result = nullptr);

/// cohesion_fit.json of an outlet-reduction calibration: target, k with its interval, each
/// outlet's bracket in k and runs; `study_path` as the user gave it.
std::string ArchingCalibrationJson(const ArchingCalibrationStudy& study,
                                   const calibration::ArchingCohesionResult& r,
                                   const std::string& study_path,
                                   const ArchingSeedsResult* seeds = nullptr);

}  // namespace silo::hopper
