// The throughput benchmark scenes of `silo dem bench` and `bench_dem` (not a test):
//  - kPacking: a dense packing, spheres on an FCC lattice compressed by 0.02 % of d (12 contacts
//    each) in a box of plane walls, relaxing under gravity (nearly static);
//  - kHopper:  a conical hopper (outlet 10 d, half-angle 20 deg) with a cylinder above, filled from
//    the bottom on the same lattice and discharging through the open outlet.
// Both use Hertz-Mindlin with history and sjkr cohesion (the paper's model): d = 1 mm,
// rho = 2500 kg/m^3, E = 5e7 Pa, nu = 0.3, e = 0.85, mu = 0.5, k = 1e5 J/m^3, dt = 2e-6 s
// (about 10 % of the Rayleigh time), skin 0.25 d by default (`skin`). WriteLiggghtsData exports the
// same initial state for LIGGGHTS 3.8 (`read_data`, atom_style granular), so both codes run the
// same scene.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "silo/dem/simulation.hpp"

namespace silo::dem {

struct BenchmarkOptions {
  enum class Scene { kPacking, kHopper };
  Scene scene = Scene::kPacking;
  std::size_t particles = 20000;                    ///< N (>= 10)
  int threads = 1;                                  ///< OpenMP threads (>= 1)
  std::int64_t steps = 200;                         ///< timed steps (>= 1)
  std::int64_t warmup_steps = 20;                   ///< untimed steps first (>= 0)
  double diameter = 1.0e-3;                         ///< d [m] (> 0)
  double time_step = 2.0e-6;                        ///< dt [s] (> 0)
  double cohesion = 1.0e5;                          ///< k [J/m^3] (>= 0)
  double skin = 2.5e-4;                             ///< Verlet skin [m] (> 0, <= diameter)
  PrefetchPolicy prefetch = PrefetchPolicy::kAuto;  ///< SimulationOptions::prefetch
  bool adapt_threads = true;                        ///< SimulationOptions::adapt_threads
  double barrier_spin = kDefaultBarrierSpin;        ///< SimulationOptions::barrier_spin [s]
  bool IsValid(std::string* error) const;
};

struct BenchmarkResult {
  std::size_t particles = 0;
  int threads = 0;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double particle_steps_per_second = 0.0;
  double bytes_per_particle = 0.0;
  double contacts_per_particle = 0.0;  ///< touching pairs + wall contacts per particle, at the end
  std::int64_t rebuilds = 0;
  std::int64_t sorts = 0;    ///< builds that re-ordered the particles (incl. one at set-up)
  TimeStepReport time_step;  ///< bounds and derived stiffness of the scene
  double translational_energy = 0.0;  ///< sum m v^2/2 at the end [J] (LIGGGHTS' thermo KinEng)
  bool prefetching = false;           ///< the pair loop prefetched (at the last step)
  int step_threads = 0;               ///< threads of the last step (adapt_threads)
  int thread_switches = 0;            ///< times adapt_threads changed the count
  std::int64_t one_thread_steps = 0;  ///< steps (warm-up included) adapt_threads ran on one thread
};

/// Builds the scene (initialised, not yet stepped).
std::unique_ptr<Simulation> MakeBenchmarkScene(const BenchmarkOptions& options);
/// Builds, warms up and times the scene.
BenchmarkResult RunBenchmark(const BenchmarkOptions& options);
/// Box of the packing scene [m] (lo, hi), for the LIGGGHTS walls.
void PackingBox(const BenchmarkOptions& options, Vec3* lo, Vec3* hi);

/// Geometry of the hopper scene [m]: cone from (r_bottom, z = 0) to (r_top, z = cone_height),
/// a cylinder of radius r_top above; particles below sink_z are removed.
struct HopperGeometry {
  double r_bottom = 0.0, r_top = 0.0, cone_height = 0.0, sink_z = 0.0;
};
HopperGeometry BenchmarkHopperGeometry(const BenchmarkOptions& options);
/// Simulation box enclosing a scene [m]: the packing box, or the hopper down to its sink.
void SceneBox(const Simulation& sim, const BenchmarkOptions& options, Vec3* lo, Vec3* hi);
/// LIGGGHTS `read_data` file of the scene's particles: "id type diameter density x y z".
void WriteLiggghtsData(const Simulation& sim, const Vec3& lo, const Vec3& hi,
                       const std::string& path);

}  // namespace silo::dem
