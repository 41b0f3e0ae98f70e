// TOMAS (Eq. 1) fitted to the outlet velocity of one finished hopper run: the one rule that the
// studies, the cohesion calibration and the run report all use (issue 15), so that study.json and
// a run's report.html show the same t76 and b_min.
//
// The rule: no fit of an arched run. The fit window is t <= the stationary window's end; a run
// without a stationary window (clumpy flow) is fitted until 80 % of its initial mass has left.
// The fixed TOMAS parameters are the scene's (TomasParametersOf) with the run's outlet porosity
// clamped to [0.3, 0.95] (the range where Eq. (1)'s bulk density is meaningful for spheres), or
// 0.45 when none was measured.
#pragma once

#include <optional>
#include <string>

#include "silo/calibration/tomas_fit.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

/// What the rule chose for a run (for captions and notes).
struct RunFitWindow {
  double t_max = 0;                ///< end of the fitted data [s]
  bool stationary = false;         ///< true: the stationary window's end; false: 80 % of the mass
  double porosity = 0;             ///< outlet porosity used [-]
  bool porosity_measured = false;  ///< false: the 0.45 default
};

/// Returns the fit, or std::nullopt with the reason in *note (arched run, fit refused).
std::optional<calibration::TomasFitResult> FitTomasToRun(const HopperScene& scene,
                                                         const std::string& run_dir,
                                                         std::string* note,
                                                         RunFitWindow* window = nullptr);

}  // namespace silo::hopper
