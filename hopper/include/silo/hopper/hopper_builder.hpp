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

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "silo/dem/simulation.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

struct HopperModel {
  std::unique_ptr<dem::Simulation> simulation;
  dem::OutletPlug plug;
  dem::TimeStepReport time_step;  ///< bounds and the step used
  std::size_t requested_particles = 0;
  double insertion_top = 0;  ///< top of the insertion region [m]
  double wall_top = 0;       ///< top of the (possibly extended) cylinder wall [m]
};

/// Number of particles that fill the hopper to `height` at a settled solid fraction of 0.58.
std::size_t EstimateParticleCount(const HopperScene& scene, double height);

/// Largest estimated cost of a run, in particle-steps, built without `force`: about a month of one
/// core at the solver's 5e6 particle-steps/s.
inline constexpr double kMaxParticleSteps = 1e13;

struct BuildLimits {
  /// Refuse a scene whose estimated particles x (settle + discharge steps) exceeds this.
  double max_particle_steps = kMaxParticleSteps;
  /// Read during the fill: set, BuildHopper throws silo::Interrupted.
  const std::atomic<bool>* stop_requested = nullptr;
};

/// Estimated cost of a run [particle-steps]: particles x (longest settle + max_time) / dt.
double EstimateParticleSteps(const HopperScene& scene, std::size_t particles, double time_step,
                             double insertion_top);

/// Builds and initialises the simulation with `threads` OpenMP threads. Throws InvalidParameters
/// or InputError-free silo::Error with the reason (e.g. the fill does not fit, or the estimated
/// cost exceeds limits.max_particle_steps), silo::Interrupted when stopped during the fill.
/// If `failure_dump_path` is set, the watchdog writes the last good state there (CSV) when a run
/// fails.
HopperModel BuildHopper(const HopperScene& scene, int threads,
                        const std::string& failure_dump_path = "", const BuildLimits& limits = {});

/// The hopper wall profile (r, z) for VTK output (a slot: the right wall's (x, z)).
std::vector<std::pair<double, double>> HopperProfile(const HopperScene& scene, double wall_top);
/// Writes the wall geometry as .vtp: the cone and cylinder revolved about z, or the slot's walls
/// extruded along y over the periodic depth.
void WriteHopperVtp(const std::string& path, const HopperScene& scene, double wall_top);

}  // namespace silo::hopper
