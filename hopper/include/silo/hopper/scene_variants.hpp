// Operations on a scene: the variants a study, a calibration and an outlet reduction make of one
// scene (another cohesion energy density, outlet or modulus), and the TOMAS parameters a scene
// stands for. They live with the scene so that every caller derives a variant the same way (a
// study case, a calibration run and the outlet reduction's short fills all call down into these).
#pragma once

#include "silo/hopper/scene.hpp"
#include "silo/tomas/outflow_parameters.hpp"

namespace silo::hopper {

/// The scene with cohesion energy density k [J/m^3] applied (particle-particle, and particle-wall
/// if wall_cohesion_follows); a scene with cohesion_model "none" gets "sjkr" (else k would have no
/// effect). The name gets "_k<k>".
HopperScene WithCohesion(const HopperScene& scene, double k, bool wall_cohesion_follows);

/// The scene with outlet diameter (or slot width) `outlet_diameter` [m], keeping the cone top, the
/// half-angle and the fill level (the cone extends downwards), as the paper's outlet reduction
/// does.
HopperScene WithOutlet(const HopperScene& scene, double outlet_diameter);

/// Every material with Young's modulus E [Pa]; with rescale_cohesion, k scaled by (E/E0)^(2/3)
/// (E0 the particles' modulus before), which keeps sjkr's pull-off force (~ k^3 / E^2) the same.
HopperScene WithYoungsModulus(const HopperScene& scene, double youngs_modulus,
                              bool rescale_cohesion);

/// TOMAS parameters matching a scene (geometry, particles, air), with the given bulk porosity [-]:
/// a cone, or for a slot TOMAS' wedge with the slot's periodic depth as its length.
tomas::OutflowParameters TomasParametersOf(const HopperScene& scene, double porosity);

}  // namespace silo::hopper
