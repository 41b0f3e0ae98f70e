// One hopper discharge, as the paper runs it: fill (insertion without overlap), settle until the
// kinetic energy per particle is below the criterion, open the outlet (t = 0), discharge, measure.
//
// Outputs in the run folder (every file written atomically):
//   timeseries.csv      t, v_outlet, mass_flow, discharged_mass, particles_left,
//                       outlet_solid_fraction, v_mean_axial, particles_in_zone (at the interval)
//   radial_profile.csv  r, v_axial, samples: radial profile of the axial outlet velocity,
//                       averaged over the detected stationary window (paper Fig. 7)
//   slot_profile.csv    instead, for a slot: x, x_over_half_width, v_axial, samples across
//                       the whole slot width (2 x radial_bins strips)
//   fields_t<t>.csv     r-z coarse-grained solid fraction, porosity and velocity (Figs. 3, 5, 6);
//                       for a slot x-z fields (columns x, z, ..., v_x, v_z, v_y) over the depth
//   particles.pvd, particles_<n>.vtu, hopper.vtp   VTK snapshots and wall geometry (ParaView)
//   summary.json        steady values, t76, arched, counts, timing, the scene and derived values;
//                       geometry ("cone"/"slot"); a slot adds depth and mass_flow_per_depth
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "silo/hopper/scene.hpp"

namespace silo::hopper {

struct RunOptions {
  std::string out_dir = "out/run";
  int threads = 1;
  bool resume = false;        ///< continue from out_dir/checkpoint.bin
  bool progress = true;       ///< progress bar on a terminal, plain lines otherwise
  std::string packing_cache;  ///< folder of cached settled packings ("" = out_dir/../packings)
                              ///< checkpoint.bin in out_dir every checkpoint_interval
  /// Set asynchronously (SIGINT/SIGTERM): the run writes a checkpoint and stops cleanly. Read
  /// every kStopPollSteps steps and before each particle of the fill.
  const std::atomic<bool>* stop_requested = nullptr;
  /// Run even if the estimated cost exceeds hopper::kMaxParticleSteps (`silo dem run --force`).
  bool force = false;
};

/// Steps between two reads of RunOptions::stop_requested.
inline constexpr std::int64_t kStopPollSteps = 64;

struct RunSummary {
  bool completed = false;  ///< false when stopped by a signal (resumable)
  bool arched = false;
  double arched_at = 0;  ///< [s]
  std::string end_reason;
  double mass_flow_steady = 0;  ///< [kg/s]
  double v_outlet_steady = 0;   ///< [m/s]
  double outlet_porosity = 0;   ///< [-]
  double t76_measured = 0;      ///< time to 76 % of the steady outlet velocity [s]
  double stationary_start = 0, stationary_end = 0;  ///< [s]
  bool stationary_found = false;
  std::size_t particles = 0;    ///< inserted
  std::int64_t steps = 0;       ///< all phases (a reused packing's settling steps included)
  bool packing_reused = false;  ///< the settled packing came from the cache (not settled here)
  double wall_time_s = 0;
  double particle_steps = 0;             ///< sum over executed steps of the particles present [-]
  double particle_steps_per_second = 0;  ///< particle_steps / wall_time_s [1/s]
  /// Of the solver's thread adapter (dem/thread_adapter.hpp) with threads > 1, over all of the
  /// run's processes: changes of the thread count, and steps it ran on one thread (when another
  /// process held a core, or while probing); 0 on one thread.
  std::int64_t thread_switches = 0, one_thread_steps = 0;
  double discharged_mass = 0;  ///< [kg]
  double initial_mass = 0;     ///< [kg]
  double remaining_mass = 0;   ///< [kg]
};

RunSummary RunHopper(const HopperScene& scene, const RunOptions& options);

}  // namespace silo::hopper
