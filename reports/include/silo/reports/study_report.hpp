// The report of a study folder (`silo study` output: study.json and runs/): the paper's figures
// for all cases side by side - outlet velocity over time with the fitted TOMAS curves (Fig. 4),
// mass flow (Fig. 8), radial profiles (Fig. 7), force-displacement curves of the cohesion levels
// (Fig. 1) - and Table 2 with b_min/b from the outlet reduction, from the TOMAS fits, from Jenike
// where shear data exist, and the paper's published values; with several fill seeds per outlet
// also b50/b with its interval, a P(arch) figure per case, what running on to the cap changed and
// how b50 moves with the no-flow hold and the observation window (arching_report.hpp). Each
// case's run also gets its own run report (run_report.hpp), linked from the study report. Every
// number comes from the study's files and the report names them.
#pragma once

#include <string>

namespace silo::reports {

/// Writes html_path for study_dir and a report.html in each case's run folder.
void WriteStudyReport(const std::string& study_dir, const std::string& html_path);

}  // namespace silo::reports
