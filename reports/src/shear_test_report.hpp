// The study report's shear-test part (issue 14): Jenike's b_min of each case for Table 2, and a
// section with the virtual shear tests (shear stress against displacement, yield loci with Mohr
// circles, the flow function against sigma_1/ff) and the Jenike chain's numbers. Reads only
// study.json's "shear_tests" and the curves/*.csv of the test folders it names.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "silo/reports/html_report.hpp"

namespace silo::reports {

/// Table 2's Jenike cell for `case_name`: b_min/b (with every seed's value when there are
/// several), the verdict, or why there is none.
std::string JenikeBminCell(const nlohmann::json& study, const std::string& case_name);

/// The section; nothing when the study has no shear tests. With [[shear_test.setting]]s it shows
/// the tests of the speed-vs-error reference (else of the first setting).
void AddShearTestSection(HtmlReport& report, const nlohmann::json& study);

/// The shear tester's speed against its error (study.json "shear_speed_vs_error", or the one
/// scripts/demo --full writes into DIR/shear_speed_vs_error/): a table per case and a cost-error
/// figure; nothing when neither exists.
void AddShearSpeedVsErrorSection(HtmlReport& report, const nlohmann::json& study,
                                 const std::string& dir);

}  // namespace silo::reports
