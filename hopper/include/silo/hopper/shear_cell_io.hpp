// Files of the virtual shear tester (shear_cell.hpp): the shear-cell scene (TOML, its own format,
// docs/shear_test.md), and the outputs: the shear-test file in the format `silo jenike` reads
// (docs/jenike.md), one CSV of shear stress against displacement per test, summary.json.
//
// Scene format (unknown keys rejected with file:line):
//   name = "..."                       optional
//   hopper_scene = "small_cohesive.toml"   required; relative to this file: particles, materials,
//                                      contact (incl. [contact.wall]) and time step are taken from
//                                      it
//   [test]      kind = "shear_cell"    required
//   [cell]      width = 8, height = 10 [particle diameters], count = 0, seed = 1
//   [contact]   cohesion_energy_density = "0.1 MJ/m^3"   optional override of the particle pairs
//               (the walls follow where the hopper scene's wall k equals its particle k)
//   [procedure] pre_shear_stresses = [100, 300, 1000] [Pa], shear_fractions, inertial_number,
//               max_inertial_number, allow_fast_shear, pre_shear_strain, failure_strain, ...
//   [wall_test] stresses = [1000, 500, 250] [Pa] (decreasing), strain_per_point
#pragma once

#include <optional>
#include <string>

#include "silo/hopper/shear_cell.hpp"

namespace silo::hopper {

ShearCellScene ReadShearCellScene(const std::string& path);

/// Replaces the particle-particle cohesion energy density k [J/m^3]; the particle-wall k too where
/// it equalled the particle-particle k.
void SetShearCellCohesion(ShearCellScene& scene, double cohesion_energy_density);

/// The shear-test file (TOML, stress_unit = "Pa"): one [[level]] per consolidation level (the
/// steady pre-shear point, the peaks of the shear-to-failure runs, the bulk density), [wall] if a
/// wall test was run.
std::string ShearTestToml(const ShearTestResult& result);
void WriteShearTestFile(const ShearTestResult& result, const std::string& path);

/// One CSV per run in `dir` (created): <label>.csv with time [s], displacement [m], strain [-],
/// sigma [Pa], tau [Pa], gap [m]. Returns the file names.
std::vector<std::string> WriteShearCurves(const ShearTestResult& result, const std::string& dir);

/// Every input that changes a shear test's result, as text (materials, pairs, contact models,
/// time step, cell, procedure; not the name or source): the key of a cached shear test.
std::string DescribeShearCellScene(const ShearCellScene& scene);

/// summary.json text: cell, cost, every run's point, inertial number, drift, warnings.
std::string ShearSummaryJson(const ShearCellScene& scene, const ShearTestResult& result);

}  // namespace silo::hopper
