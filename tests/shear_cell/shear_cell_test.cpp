#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "silo/core/error.hpp"
#include "silo/hopper/shear_cell.hpp"

namespace silo::hopper {
namespace {

ShearCellScene SmallScene(double cohesion) {
  ShearCellScene s;
  s.particle_material = {"particle", 10e6, 0.3, 1190};
  s.wall_material = {"wall", 10e6, 0.3, 1190};
  s.diameter_min = s.diameter_max = 1e-3;
  s.particle_particle = {0.5, 0.5, 0.0, cohesion};
  s.particle_wall = s.particle_particle;
  s.time.step_fraction = 0.15;
  s.cell.width_diameters = 6;
  s.cell.height_diameters = 8;
  s.procedure.pre_shear_stresses = {1000};
  s.procedure.pre_shear_strain = 0.4;
  s.procedure.failure_strain = 0.1;
  return s;
}

TEST(ShearCell, Explore) {
  ShearCellScene s = SmallScene(0);
  ShearRunOptions o;
  o.progress = [](const std::string& l) { std::printf("%s\n", l.c_str()); std::fflush(stdout); };
  const auto r = RunShearTests(s, o);
  std::printf("bulk %zu grains %zu dt %g psteps %g wall %g s\n", r.bulk_particles, r.wall_grains, r.time_step,
              r.particle_steps, r.wall_seconds);
  for (const auto& l : r.levels) {
    const auto& p = l.pre_shear;
    std::printf("pre: sigma %g tau %g ratio %g (%g deg) drift %g rho %g I %g V %g\n", p.sigma, p.tau, p.tau / p.sigma,
                std::atan(p.tau / p.sigma) * 180 / std::numbers::pi, p.steady_drift, p.bulk_density,
                p.inertial_number, p.shear_speed);
    for (std::size_t i = 0; i < p.curve.size(); i += p.curve.size() / 20)
      std::printf("   %g %g %g %g\n", p.curve[i].strain, p.curve[i].sigma, p.curve[i].tau, p.curve[i].gap);
    for (const auto& q : l.shear)
      std::printf("shear: target %g sigma %g tau %g peak strain %g inside %d rho %g\n", q.sigma_target, q.sigma,
                  q.tau, q.peak_strain, q.peak_inside, q.bulk_density);
  }
  for (const auto& w : r.warnings) std::printf("warning: %s\n", w.c_str());
}

}  // namespace
}  // namespace silo::hopper
