// The virtual shear tester's speed against its error (issue 35): every [[shear_test.setting]]
// (inertial number, cell width) of a study against the reference setting, case by case, with the
// seed scatter as the yardstick.
//
// Per case and setting the quantities the Jenike chain needs are averaged over the fill seeds:
// sigma_c at each consolidation level [Pa], and the chain's phi_e [deg], phi_x [deg], ff and
// b_min/b at the critical point. The rule: a setting is *within the seed scatter* for a quantity
// when its mean differs from the reference's mean by at most the pooled single-seed standard
// deviation s = sqrt((s_setting^2 + s_reference^2) / 2), i.e. the faster setting moves the answer
// less than changing the fill seed does. With 3 seeds per setting the test has little power
// against a bias below s; the table shows the differences so that a reader can judge. A quantity
// that no seed of either setting has (e.g. b_min of a free-flowing material) agrees; one that only
// one side has, or with fewer than 2 values on a side, does not. A setting is *comparable* for a
// case when every quantity is within; the recommendation is the cheapest setting (mean
// particle-steps of its tests) comparable for every case.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "silo/studies/study_shear_test.hpp"

namespace silo::studies {

/// One quantity of one (case, setting) against the reference setting.
struct ShearQuantityError {
  std::string name;                    ///< e.g. "sigma_c at 50 Pa", "phi_e", "ff", "b_min_over_b"
  std::string unit;                    ///< "Pa", "deg", "-"
  std::size_t n = 0, reference_n = 0;  ///< seeds with a value
  double mean = 0, sd = 0;             ///< over the seeds (sd: sample, n - 1)
  double reference_mean = 0, reference_sd = 0;
  double difference = 0;  ///< mean - reference_mean
  double scatter = 0;     ///< pooled single-seed sd [unit]
  bool within = false;    ///< |difference| <= scatter (see the rule above)
};

struct ShearSpeedVsErrorRow {
  std::string case_name, setting;
  double inertial_number = 0, width_diameters = 0;
  std::size_t seeds = 0;
  double particle_steps = 0;  ///< mean per test [-]
  double wall_seconds = 0;    ///< mean per test [s] (shared cores: particle-steps is the cost)
  std::vector<ShearQuantityError> quantities;
  bool comparable = false;  ///< every quantity within the seed scatter
};

struct ShearSpeedVsError {
  std::string reference;
  std::vector<ShearSpeedVsErrorRow> rows;  ///< per case, then per setting in the study's order
  std::string recommended;                 ///< the cheapest setting comparable for every case
  std::string recommendation;              ///< one sentence: which, its cost against the reference
};

/// The table from a study's shear-test results (every (case, setting, seed)); `levels` are the
/// consolidation stresses [Pa] that name the sigma_c rows. Throws Error when the reference
/// setting has no result.
ShearSpeedVsError CompareShearSettings(const std::vector<ShearTestCaseResult>& results,
                                       const std::vector<ShearTestSetting>& settings,
                                       const std::string& reference,
                                       const std::vector<double>& levels);

/// study.json's "shear_speed_vs_error".
std::string ShearSpeedVsErrorJson(const ShearSpeedVsError& table);

}  // namespace silo::studies
