// The report of one hopper run (a `silo dem run` output folder) as one self-contained HTML page.
//
// Contents, each with the file its numbers come from: a summary table (summary.json); the outlet
// velocity over time with the TOMAS curve fitted to it (calibration::FitTomas up to the end of
// the stationary window) and the one predicted without fitting (tomas::Predict), with residuals
// and a table of the fitted parameters (paper Fig. 4; timeseries.csv and the scene file named in
// summary.json); the mass flow over time (Fig. 8, timeseries.csv); the radial profile of the
// outlet velocity (Fig. 7, radial_profile.csv); r-z maps of porosity and speed for each
// fields_t*.csv (Figs. 3, 5, 6); and the run metadata. What cannot be shown (a missing file, an
// arched run without a stationary window, a fit that failed) is said in words: the page never
// shows NaN or an empty value.
//
// Throws silo::Error if run_dir has no readable summary.json, and reports::PlotError if gnuplot
// is missing or fails.
#pragma once

#include <string>

#include "silo/hopper/scene.hpp"

namespace silo::reports {

void WriteRunReport(const std::string& run_dir, const std::string& html_path);
/// The same with the run's scene given (a study case: the base scene with the case's overrides,
/// which the scene file named in summary.json does not describe); `scene_label` says where it came
/// from. The scene must match summary.json's scene_echo.
void WriteRunReport(const std::string& run_dir, const std::string& html_path,
                    const hopper::HopperScene* scene, const std::string& scene_label);

}  // namespace silo::reports
