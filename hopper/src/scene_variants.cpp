#include "silo/hopper/scene_variants.hpp"

#include <fmt/format.h>

#include <cmath>

namespace silo::hopper {

HopperScene WithCohesion(const HopperScene& scene, double k, bool wall_cohesion_follows) {
  HopperScene s = scene;
  // A scene without a cohesion model gets LIGGGHTS' sjkr, else k would have no effect.
  if (s.cohesion_model == dem::CohesionChoice::kNone && k > 0)
    s.cohesion_model = dem::CohesionChoice::kSjkr;
  s.particle_particle.cohesion_energy_density = k;
  if (wall_cohesion_follows) s.particle_wall.cohesion_energy_density = k;
  s.name = fmt::format("{}_k{:.4g}", scene.name, k);
  return s;
}

HopperScene WithOutlet(const HopperScene& scene, double b) {
  HopperScene s = scene;
  const double dh =
      0.5 * (scene.geometry.outlet_diameter - b) / std::tan(scene.geometry.half_angle);
  s.geometry.outlet_diameter = b;
  s.geometry.cone_height = scene.geometry.cone_height + dh;  // same top, same half-angle
  if (s.fill.height > 0) s.fill.height += dh;                // same fill level
  return s;
}

HopperScene WithYoungsModulus(const HopperScene& scene, double youngs_modulus,
                              bool rescale_cohesion) {
  HopperScene s = scene;
  const double ratio =
      youngs_modulus / s.materials.at(s.MaterialIndex(s.particles.material)).youngs_modulus;
  for (auto& m : s.materials) m.youngs_modulus = youngs_modulus;
  if (rescale_cohesion) {  // same sjkr pull-off force: pull-off ~ k^3 / E^2
    const double f = std::cbrt(ratio * ratio);
    s.particle_particle.cohesion_energy_density *= f;
    s.particle_wall.cohesion_energy_density *= f;
  }
  return s;
}

tomas::OutflowParameters TomasParametersOf(const HopperScene& scene, double porosity) {
  tomas::OutflowParameters p;
  p.outlet_width = scene.geometry.outlet_diameter;  // b: outlet diameter, or the slot width
  p.hopper_half_angle = scene.geometry.half_angle;
  p.shape = scene.geometry.IsSlot() ? tomas::HopperShape::kWedge : tomas::HopperShape::kCone;
  // Plane flow: TOMAS' wedge gives the mass flow per slot_length; the DEM slot's is the depth.
  if (scene.geometry.IsSlot()) p.slot_length = scene.geometry.depth;
  p.particle_diameter = scene.particles.MeanDiameter();
  p.particle_density = scene.materials.at(scene.MaterialIndex(scene.particles.material)).density;
  p.porosity = porosity;
  p.fluid_viscosity = scene.drag ? scene.fluid.viscosity : 0.0;
  p.fluid_density = scene.drag ? scene.fluid.density : 0.0;
  p.drag = scene.drag ? tomas::DragLaw::kLaminar : tomas::DragLaw::kNone;
  return p;
}

}  // namespace silo::hopper
