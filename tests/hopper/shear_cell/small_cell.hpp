// The small shear cell both shear-cell test files use: 6 x 6 x 8 diameters (about 330 spheres),
// E = 10 MPa, d = 1 mm, e = 0.5, mu = 0.5, one level at 1 kPa, pre-shear 0.3 and failure 0.08
// strain, shears at 0.25, 0.5 and 0.75 of it, I = 1e-3. Every setting the tests' numbers depend on
// is set here, not taken from ShearProcedure's defaults (which the shear-test studies tune): the
// measured references in the tests hold for this cell only.
#pragma once

#include <cstdint>

#include "silo/hopper/shear_cell.hpp"

namespace silo::hopper::testing {

inline ShearCellScene SmallShearCell(double cohesion, std::uint64_t seed = 1) {
  ShearCellScene s;
  s.name = "test cell";
  s.particle_material = {"particle", 10e6, 0.3, 1190};
  s.wall_material = {"wall", 10e6, 0.3, 1190};
  s.diameter_min = s.diameter_max = 1e-3;
  s.particle_particle = {0.5, 0.5, 0.0, cohesion};
  s.particle_wall = s.particle_particle;
  s.time.step_fraction = 0.15;
  s.cell.width_diameters = 6;
  s.cell.height_diameters = 8;
  s.cell.seed = seed;
  s.procedure.pre_shear_stresses = {1000};
  s.procedure.pre_shear_strain = 0.3;
  s.procedure.failure_strain = 0.08;
  s.procedure.shear_fractions = {0.25, 0.5, 0.75};
  s.procedure.inertial_number = 1e-3;
  s.procedure.max_inertial_number = 1e-3;
  s.procedure.allow_fast_shear = false;
  return s;
}

/// A tiny cell for seed ensembles: 4 x 4 x 5 diameters (about 90 spheres, ~1 s a fill with the
/// wall test), the small cell's material, level and rate; two short shears (0.4 and 0.7 of the
/// pre-shear stress, 0.02 strain: only the pre-shear point and the wall point are read) and a
/// wall test at 1 kPa over 0.2 strain.
inline ShearCellScene TinyShearCell(std::uint64_t seed) {
  ShearCellScene s = SmallShearCell(0.0, seed);
  s.cell.width_diameters = 4;
  s.cell.height_diameters = 5;
  s.procedure.shear_fractions = {0.4, 0.7};
  s.procedure.failure_strain = 0.02;
  s.procedure.wall_stresses = {1000};
  s.procedure.wall_strain_per_point = 0.2;
  return s;
}

}  // namespace silo::hopper::testing
