// A study's shear-test step (issue 14): for each chosen case, the virtual Jenike shear tester
// (shear_cell.hpp) on the case's own material (its scene: particles, materials, contact, k, time
// step), then the Jenike chain (tomas/shear_test_material.hpp) for the case's hopper (cone, its
// half-angle), so that b_min from Jenike stands beside b_min from the outlet reduction and from
// the TOMAS fit in Table 2.
//
// Study file section (paths relative to the study file):
//   [shear_test]
//   scene = "scenes/shear_paper_demo.toml"   # the cell and the procedure; its hopper_scene is
//                                            # not used: the material is each case's
//   cases = ["floor", "k1", "k2", "k3"]      # names of [[case]]s
//   seeds = [1]                              # cell fill seeds (several: the seed scatter)
//   arch_factor = "jenike"                   # H(theta): jenike | leung | tomas
//   [[shear_test.setting]]                   # optional (issue 35): run every (case, seed) at
//   name = "I1e-2_w8"                        # each setting instead of the scene's own; each
//   inertial_number = 1e-2                   # overrides the scene's inertial number and/or
//   width = 8                                # the cell width [d] (fast shear is allowed: the
//                                            # study measures what it costs)
//   [shear_test.speed_vs_error]              # optional: every setting against the reference
//   reference = "I1e-3_w8"                   # (shear_speed_vs_error.hpp)
//
// Each test is cached like a DEM run: <out>/shear_tests/<16-hex hash of the shear-cell scene>/
// holds shear_test.toml, curves/*.csv and summary.json (written last: a folder without it is run
// again; a shear test has no checkpoint, so an interrupted one restarts).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "silo/core/input_table.hpp"
#include "silo/hopper/run_pool.hpp"
#include "silo/hopper/scene.hpp"
#include "silo/hopper/shear_cell.hpp"
#include "silo/tomas/critical_outlet.hpp"

namespace silo::studies {

using hopper::HopperScene;
using hopper::RunSlots;
using hopper::ShearCellGeometry;
using hopper::ShearProcedure;

/// A variant of the tester's procedure: the cell and procedure of the scene with these changed.
struct ShearTestSetting {
  std::string name;            ///< "" = the scene's own setting (no [[shear_test.setting]])
  double inertial_number = 0;  ///< I of every shear phase [-]
  double width_diameters = 0;  ///< cell width L / d [-]
};

struct ShearTestSpec {
  std::string scene_path;  ///< the shear-cell scene file (cell and procedure)
  ShearCellGeometry cell;
  ShearProcedure procedure;
  std::vector<std::string> cases;  ///< study cases to test
  std::vector<std::uint64_t> seeds{1};
  tomas::jenike::ArchFactorChoice arch_factor = tomas::jenike::ArchFactorChoice::kJenike;
  /// One entry (the scene's own, name "") unless the study gives [[shear_test.setting]]s.
  std::vector<ShearTestSetting> settings;
  std::string speed_vs_error_reference;  ///< a setting's name; "" = no speed-vs-error table
};

/// Reads [shear_test]; `study_dir` resolves the scene path. Case names are checked by the caller.
ShearTestSpec ReadShearTestSpec(const InputTable& table, const std::string& study_dir);

/// One consolidation level as the Jenike chain evaluated it.
struct ShearLevelSummary {
  double sigma_pre = 0, tau_pre = 0;               ///< steady pre-shear point [Pa]
  std::vector<std::pair<double, double>> failure;  ///< (sigma, tau) of the shear to failure [Pa]
  bool evaluated = false;         ///< the Jenike chain accepted the points (below are set)
  double phi_lin = 0, tau_c = 0;  ///< linear yield locus: angle [rad], intercept [Pa]
  double sigma_1 = 0, sigma_2 = 0, sigma_c = 0;  ///< Mohr circles [Pa]
  double phi_e = 0;                              ///< effective angle of internal friction [rad]
  double bulk_density = 0;                       ///< [kg/m^3]
};

struct ShearTestCaseResult {
  std::string name;  ///< the case
  std::uint64_t seed = 1;
  std::string setting;         ///< the setting's name ("" = the scene's own)
  double inertial_number = 0;  ///< requested I of the shear phases [-]
  double width_diameters = 0;  ///< cell width [d]
  std::string dir;             ///< the cached test's folder
  bool reused = false;
  double cohesion_energy_density = 0;  ///< k [J/m^3]
  double outlet_diameter = 0;          ///< the case's b [m]
  double half_angle = 0;               ///< the case's hopper half-angle [rad]
  double particle_steps = 0, wall_seconds = 0, max_inertial_number = 0;
  std::vector<std::string> warnings;  ///< from the shear tester
  std::vector<ShearLevelSummary> levels;
  std::vector<std::pair<double, double>> wall;  ///< (sigma_w, tau_w) [Pa]
  // The Jenike chain (empty optionals where it gave no number; `error` when it refused the data).
  std::string error;
  /// Levels the chain refused alone, each "level N (sigma_pre X Pa): why", when it refused the
  /// whole test: the numbers below are then those of the other levels.
  std::vector<std::string> refused_levels;
  std::string verdict, explanation, flow_function;  ///< verdict name, one sentence, fitted formula
  double flow_function_intercept = 0, flow_function_slope = 0;  ///< linear fit [Pa], [-]
  std::optional<double> flow_factor, sigma_1_crit, sigma_c_crit, phi_e, phi_x, b_min;  ///< SI, rad
  double bulk_density_crit = 0;                                                        ///< [kg/m^3]
  bool extrapolated = false;  ///< the critical point lies outside the tested stresses
};

/// Runs (or reuses) the shear test of every (case, setting, seed) on the study's slots and
/// evaluates each; results in that order.
/// `scenes` holds the cases' hopper scenes, by name, in the order of spec.cases.
std::vector<ShearTestCaseResult> RunShearTestStep(
    const ShearTestSpec& spec, const std::vector<std::pair<std::string, HopperScene>>& scenes,
    const std::string& out_dir, RunSlots* slots, int threads, bool progress);

/// The yield locus and Mohr circles of each level of r (its record: r.levels, r.wall, r.half_angle)
/// and the Jenike chain's answer for the case's cone: on r.dir/shear_test.toml as `silo jenike`
/// reads it; where the chain refuses that, on the levels it accepts one by one (at least 2), with
/// the others in r.refused_levels; else r.error says why.
void EvaluateShearTestCase(ShearTestCaseResult& r, const ShearTestSpec& spec);

/// The study.json entry of one result.
std::string ShearTestCaseJson(const ShearTestCaseResult& r);

}  // namespace silo::studies
