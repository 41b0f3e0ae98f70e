// A DEM run: particles, walls, materials and the composed contact model advanced with a fixed step.
//
// Contract. Fill particles() and walls(), call Initialize() (validates the options, the materials
// and the walls, checks the step against the Rayleigh/Hertz bounds, refuses overlapping initial
// particles unless allowed, builds the neighbour lists and computes the first forces), then Step().
// Step() throws StabilityError (stability_watchdog.hpp) when the watchdog fires, after writing the
// last good state if a dump path is set. Forces per step: gravity, Kaskas drag (optional), and
// ContactModel<Cohesion, Rolling> for every touching pair and particle-wall contact, chosen at
// Initialize() from the options and compiled per combination, so disabled features cost nothing.
//
// Speed. Verlet half list by persistent id with a skin, rebuilt when a particle has moved more
// than skin/2; particles sorted into cell order (in strips where planes are wide,
// neighbor_list.hpp) every `sort_interval` rebuilds; one OpenMP parallel region per step (drift,
// forces, kick; a rebuild leaves it). The force loop (openmp_force_evaluator.hpp) cuts the owners
// into one chunk per thread balanced by list length, each adding into its own buffer over the
// particle indices it reaches; the buffers are summed in chunk order: results are bitwise
// reproducible for a given thread count. The reference backend (ForceBackend::kBruteForce) rebuilds
// O(N^2) lists without skin every step and evaluates them with the plain per-contact loop on one
// thread (reference_force_evaluator.hpp).
//
// Structure. Simulation is the coordinator of the time loop (simulation.cpp: Initialize, Step,
// removal). It owns the particle state (Particles), the contact state (ContactState: lists with
// history, positions at the last build), and the parts that act on them: ContactListBuilder (list
// builds and history transfer), a ForceEvaluator (force_evaluator.hpp: the seam for force
// backends: OpenMpForceEvaluator, ReferenceForceEvaluator), StabilityWatchdog (the checks and the
// last good state). Checkpoints (SaveState, RestoreState) live in simulation_checkpoint.cpp,
// energies and other diagnostics in simulation_diagnostics.cpp.
//
// Periodic boundaries (SimulationOptions::periodic, periodic.hpp): minimum-image pair geometry
// wherever pairs are evaluated, a wrapping cell list, positions wrapped into the box at every list
// rebuild (contact history is keyed by id, so it survives the wrap). A run without periodic axes
// uses a separate instantiation of the pair loop and pays nothing for them.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "silo/core/checkpoint_file.hpp"
#include "silo/core/constants.hpp"
#include "silo/dem/contact_list_builder.hpp"
#include "silo/dem/contact_model.hpp"
#include "silo/dem/contact_state.hpp"
#include "silo/dem/force_evaluator.hpp"
#include "silo/dem/kaskas_drag.hpp"
#include "silo/dem/material.hpp"
#include "silo/dem/particles.hpp"
#include "silo/dem/periodic.hpp"
#include "silo/dem/spin_barrier.hpp"
#include "silo/dem/stability_watchdog.hpp"
#include "silo/dem/thread_adapter.hpp"
#include "silo/dem/time_step.hpp"
#include "silo/dem/walls.hpp"

namespace silo::dem {

enum class ForceBackend : std::uint8_t { kVerletList, kBruteForce };

/// Sink: particles whose centre leaves the box [lo, hi] are removed and their mass accounted.
/// Along a periodic axis the box is ignored (a particle there never leaves). They are removed at
/// the first list build after they left (the removal renumbers the particles, so it needs a
/// build, and the skin brings one anyway), and at the latest at the next multiple of
/// `check_interval` steps, which forces a build of its own. Where particles leave all the time
/// (a discharge), a short interval forced a build every interval: the hopper's 50 steps cost a
/// real run 20 % of its two-thread speed (docs/dem.md, eleventh pass).
struct RemovalOptions {
  bool enabled = false;
  Vec3 lo{-1, -1, -1};       ///< [m]
  Vec3 hi{1, 1, 1};          ///< [m]
  int check_interval = 100;  ///< latest removal, in steps after leaving (>= 1)
  bool IsValid(std::string* error) const;
};

struct SimulationOptions {
  double time_step = 1e-6;                    ///< dt [s] (> 0)
  Vec3 gravity{0.0, 0.0, -kStandardGravity};  ///< g [m/s^2]
  double skin = 0.0;  ///< Verlet skin [m] (>= 0); 0 = 0.25 x the largest diameter
  /// Neighbour rebuilds between spatial sorts (0 = never; else the first build sorts too where
  /// the cell grid's planes need strips, CellList::kStripCells).
  int sort_interval = 10;
  int threads = 1;                                  ///< OpenMP threads (>= 1)
  CohesionChoice cohesion = CohesionChoice::kSjkr;  ///< k = 0 pairs get no force either way
  RollingChoice rolling = RollingChoice::kNone;
  bool drag = false;  ///< Kaskas air drag, Eqs. (7)-(9)
  FluidOptions fluid;
  ContactSettings contact;
  ForceBackend backend = ForceBackend::kVerletList;
  /// Software prefetching in the CPU pair loop: a speed setting only, results are bitwise the
  /// same either way (force_evaluator.hpp).
  PrefetchPolicy prefetch = PrefetchPolicy::kAuto;
  /// With threads > 1: probe now and then whether one thread runs the steps faster (another
  /// process holding a core) and use it while it does (thread_adapter.hpp). A speed setting
  /// only: the steps' results are bitwise the same on 1 thread as on `threads`.
  bool adapt_threads = true;
  /// With threads > 1: how long a thread that reaches one of a step's barriers first spins
  /// before it sleeps [s] (0 <= spin <= 0.01; spin_barrier.hpp). A speed setting only: on a quiet
  /// machine the threads then meet without the ~15 us of a sleep and a wake-up; on a machine
  /// shared with other processes a waiting thread gives its core up after this time.
  double barrier_spin = kDefaultBarrierSpin;
  bool allow_initial_overlap = false;
  double max_expected_speed = 1.0;  ///< v_max for the Hertz time bound [m/s] (> 0)
  bool force_time_step = false;     ///< accept a step above 100 % of the bound
  WatchdogOptions watchdog;
  RemovalOptions removal;
  /// Periodic axes; each box length must exceed 2 x (largest diameter + skin) and hold at least
  /// three cells of the list, i.e. L >= 3 (d_max + skin) (checked at Initialize()).
  PeriodicOptions periodic;
  bool IsValid(std::string* error) const;
};

struct SimulationStatistics {
  std::int64_t rebuilds = 0;
  std::int64_t sorts = 0;
  std::int64_t removed_particles = 0;
  double removed_mass = 0.0;               ///< [kg]
  std::size_t pair_contacts = 0;           ///< touching pairs at the last force evaluation
  std::size_t wall_contacts = 0;           ///< touching particle-wall contacts
  double max_overlap_fraction = 0.0;       ///< largest overlap / smaller radius [-]
  std::uint32_t max_overlap_particle = 0;  ///< id of the particle with that overlap
  bool prefetching = false;           ///< the last force evaluation prefetched (PrefetchPolicy)
  int step_threads = 1;               ///< threads the last step ran on (adapt_threads)
  int thread_switches = 0;            ///< times adapt_threads changed the count
  std::int64_t one_thread_steps = 0;  ///< steps adapt_threads ran on one thread (probes included)
};

class Simulation {
 public:
  Simulation(MaterialTable materials, SimulationOptions options);

  Particles& particles() { return particles_; }
  const Particles& particles() const { return particles_; }
  Walls& walls() { return walls_; }
  const Walls& walls() const { return walls_; }
  const MaterialTable& materials() const { return materials_; }
  const SimulationOptions& options() const { return options_; }

  void Initialize();
  /// Replaces the properties of the (a, b) material pair between steps (e.g. cohesion switched on
  /// when a hopper opens after a non-cohesive settle). The time-step bound depends only on the
  /// materials, so it is unchanged; the contact kernel was chosen by options().cohesion.
  void SetPairProperties(std::uint16_t a, std::uint16_t b, const PairProperties& properties);
  void Step(std::int64_t steps = 1);

  std::int64_t step() const { return step_; }
  double time() const { return time_; }  ///< [s]
  double skin() const { return skin_; }  ///< effective skin [m]
  const TimeStepReport& time_step_report() const { return time_step_report_; }
  const SimulationStatistics& statistics() const { return stats_; }

  /// Sum of the Hertz elastic energies of all touching contacts (normal part) [J].
  double ElasticEnergy() const;
  /// Gravitational potential energy -sum m g.x [J].
  double GravitationalEnergy() const;
  /// Touching pairs as sorted (smaller id, larger id); walls as (id, 0xFFFF0000 + wall index).
  std::vector<std::array<std::uint32_t, 2>> TouchingContacts() const;
  /// Bytes held by particles, lists, buffers and snapshots.
  std::size_t MemoryBytes() const;
  /// Writes the current state as CSV (stability_watchdog.hpp format), atomically.
  void WriteState(const std::string& path) const;

  /// Stores the complete solver state in `file` (sections "dem.*"): every particle array incl.
  /// forces (the next half kick uses them), the pair and wall lists with their history and keys,
  /// the positions at the last build, the walls' active and edge flags, step, time, statistics.
  void SaveState(CheckpointFile& file) const;
  /// Restores a SaveState() state into a Simulation built from the same materials, options and
  /// walls and Initialize()d. Continuing is bit-identical to the uninterrupted run for the same
  /// thread count. Throws silo::Error if the file was written for a different setup.
  void RestoreState(const CheckpointFile& file);

 private:
  /// New lists (compacting to keep[i] != 0 first, if given), then the evaluator's partition.
  void Rebuild(SortRequest sort, const std::vector<std::uint8_t>* keep = nullptr);
  void RemoveEscaped();
  /// keep[i] = 0 for each particle outside the removal box, 1 otherwise; accounts the escaped
  /// particles' number and mass as removed and returns their count.
  std::size_t MarkEscaped(std::vector<std::uint8_t>& keep);
  ForceInputs Inputs() { return {particles_, contacts_, walls_, materials_}; }
  /// Forces, torques and statistics of the current state, outside a parallel region.
  void ComputeForces();
  /// The evaluator's contact counts and largest overlap into statistics().
  void FinishForces();
  /// x_i - x_j, as the minimum image along periodic axes [m].
  Vec3 Separation(std::size_t i, std::size_t j) const {
    return box_.Image(particles_.Position(i) - particles_.Position(j));
  }
  void CheckStability() const {
    watchdog_.Check(particles_, skin_, stats_.max_overlap_fraction, stats_.max_overlap_particle,
                    step_, time_);
  }

  MaterialTable materials_;
  SimulationOptions options_;
  Particles particles_;
  Walls walls_;
  bool initialized_ = false;
  std::int64_t step_ = 0;
  double time_ = 0.0;
  double skin_ = 0.0;
  int history_size_ = 3;
  PeriodicBox box_;

  ContactState contacts_;                   // lists with history, positions at the last build
  ContactListBuilder lists_;                // fills contacts_
  std::unique_ptr<ForceEvaluator> forces_;  // reads contacts_, writes F and T
  StabilityWatchdog watchdog_;
  struct alignas(64) StepSlot {  // a cache line per thread of Step()
    double max_d2 = 0.0;         // largest squared drift since the build [m^2]
    bool unstable = false;       // a particle broke a watchdog rule
  };
  std::vector<StepSlot> slots_;
  SpinBarrier step_barrier_;      // after the drift (rebuild decision), before the region's end
  ThreadAdapter thread_adapter_;  // threads of each step (adapt_threads)
  SimulationStatistics stats_;
  TimeStepReport time_step_report_;
};

}  // namespace silo::dem
