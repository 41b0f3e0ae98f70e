// The small shear cell both shear-cell test files use: 6 x 6 x 8 diameters (about 330 spheres),
// E = 10 MPa, d = 1 mm, e = 0.5, mu = 0.5, one level at 1 kPa, pre-shear 0.3 and failure 0.08
// strain.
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
  return s;
}

}  // namespace silo::hopper::testing
