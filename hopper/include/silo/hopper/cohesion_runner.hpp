// The DEM side of the cohesion calibration (calibration/cohesion_fit.hpp): hopper runs at a
// cohesion energy density k (one per fill seed: `replicates` seeds from the scene's seed up),
// each reduced to the bulk discharge rate (discharge_rate.hpp), the steady mass flow and, if
// asked, TOMAS quantities by fitting Eq. (1) to its outlet velocity; then averaged with their
// standard errors. Runs are cached on disk by the content of their inputs (the scene with k
// applied), so an interrupted or repeated calibration reuses them.
#pragma once

#include <string>

#include "silo/calibration/cohesion_fit.hpp"
#include "silo/hopper/scene.hpp"
#include "silo/hopper/scene_variants.hpp"
#include "silo/tomas/outflow_parameters.hpp"

namespace silo::hopper {

struct CohesionRunnerOptions {
  std::string cache_dir = "out/cohesion_runs";  ///< one sub-folder per run, named by input hash
  int threads = 1;
  bool wall_cohesion_follows = true;  ///< apply k to particle-wall contacts too
  bool progress = false;
  int replicates = 1;       ///< fill seeds per k (>= 1); > 1 gives standard errors
  bool fit_tomas = true;    ///< fit TOMAS to each run (needed to match t76, b_min, v_st)
  double bulk_lower = 0.2;  ///< bulk-rate window, fractions of the discharged mass [-]
  double bulk_upper = 0.7;
};

/// A runner that runs `scene` with k for each replicate seed (cached) and averages the results.
calibration::CohesionRunner MakeDemCohesionRunner(const HopperScene& scene,
                                                  CohesionRunnerOptions options);

}  // namespace silo::hopper
