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
#pragma once

#include <string>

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

/// Runs the calibration; DEM runs are cached in runs_dir.
calibration::ArchingCohesionResult CalibrateCohesionByOutletReduction(
    const ArchingCalibrationStudy& study, const std::string& runs_dir, int threads, bool progress);

/// cohesion_fit.json of an outlet-reduction calibration: target, k with its interval, each
/// outlet's bracket in k and runs; `study_path` as the user gave it.
std::string ArchingCalibrationJson(const ArchingCalibrationStudy& study,
                                   const calibration::ArchingCohesionResult& r,
                                   const std::string& study_path);

}  // namespace silo::hopper
