// Turns a HopperScene into a ready DEM simulation of the filled hopper (before settling):
// materials and pair properties, the cone frustum (its bottom rim is the outlet edge), the
// cylinder above, the outlet plug (a disc under the outlet, removed when the outlet opens), a
// sink below the outlet, and the particles inserted without overlap (seeded) in the hopper.
// A slot (shape = "slot"): two inclined plane strips (their lower edges are the outlet edges),
// vertical strips above, a plug strip at z = 0, periodic boundaries along y over the depth, the
// sink below the outlet, and the fill in the slot (slot_hopper.hpp).
//
// Time step: the Rayleigh and Hertz bounds are computed from the smallest particle and the
// materials (time_step.hpp); dt is step_fraction of the bound, or the given step, checked
// (warning above 20 %, refusal above 100 % unless force).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "silo/dem/simulation.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

struct HopperModel {
  std::unique_ptr<dem::Simulation> simulation;
  dem::OutletPlug plug;
  dem::TimeStepReport time_step;   ///< bounds and the step used
  std::size_t requested_particles = 0;
  double insertion_top = 0;        ///< top of the insertion region [m]
  double wall_top = 0;             ///< top of the (possibly extended) cylinder wall [m]
};

/// Number of particles that fill the hopper to `height` at a settled solid fraction of 0.58.
std::size_t EstimateParticleCount(const HopperScene& scene, double height);

/// Builds and initialises the simulation with `threads` OpenMP threads. Throws InvalidParameters
/// or InputError-free silo::Error with the reason (e.g. the fill does not fit).
/// If `failure_dump_path` is set, the watchdog writes the last good state there (CSV) when a run
/// fails.
HopperModel BuildHopper(const HopperScene& scene, int threads, const std::string& failure_dump_path = "");

/// The hopper wall profile (r, z) for VTK output (a slot: the right wall's (x, z)).
std::vector<std::pair<double, double>> HopperProfile(const HopperScene& scene, double wall_top);
/// Writes the wall geometry as .vtp: the cone and cylinder revolved about z, or the slot's walls
/// extruded along y over the periodic depth.
void WriteHopperVtp(const std::string& path, const HopperScene& scene, double wall_top);

}  // namespace silo::hopper
