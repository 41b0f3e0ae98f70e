// The seam between the DEM time loop (Simulation) and the code that computes contact forces: a
// force evaluator turns the particle state and the contact lists into the force F [N] and torque
// T [N m] on every particle, updating the contacts' tangential (and rolling) history.
//
// Contract. Configure() once at Simulation::Initialize() (it picks the composed contact model of
// contact_model.hpp: Hertz + Tsuji, Mindlin + Coulomb, cohesion, rolling; and the drag and
// periodic variants), Prepare() after every list build or checkpoint restore, then per step:
// Compute(t) on each of threads() threads inside one OpenMP parallel region (or alone for one
// thread; it ends with a barrier when there are several), Reduce() over disjoint particle ranges
// after that barrier (it writes F and T), and Statistics() once after the region. The virtual
// calls happen once per thread per step (Reduce once per 1024-particle block), never per contact.
// For a given thread count an evaluator must form every sum from the same values in the same order
// on every run: restarts and runs are bitwise reproducible (tests/dem, tests/hopper/restart_test).
//
// Implementations. OpenMpForceEvaluator (openmp_force_evaluator.hpp): the CPU backend, batched
// pair kernel on OpenMP threads. ReferenceForceEvaluator (reference_force_evaluator.hpp): the
// plain per-contact loop on one thread, with the O(N^2) lists without skin rebuilt every step
// (contact_list_builder.hpp) the reference backend ForceBackend::kBruteForce, which the fast path
// is tested against (OpenMM's reference platform plays this part).
//
// Room for a CUDA backend (not written). It would implement the same five calls: Prepare() copies
// (or maps) the lists to the device, Compute() launches the pair and wall kernels (one thread per
// contact writing its force and torques into per-contact arrays, then one thread per particle
// summing its contacts, as owner and as partner, in a fixed order: deterministic sums without
// atomics), Reduce() copies F and T back. The data it needs is plain arrays only:
// the Particles columns (x, y, z, vx.., wx.., radius, mass, material, id: structure of arrays
// already), the compressed-row ContactList columns (offset, partner, history) of ContactState, the
// MaterialTable's pair parameters as a dense n_materials^2 array, and the walls as one plain array
// per wall type instead of the std::variant that Wall::Query visits per contact on the CPU (a
// device cannot visit a variant; walls.hpp would export, e.g., planes, discs, cones and strips
// each as their own struct-of-arrays). A device list build would count then fill (one pass
// counting each owner's neighbours, an exclusive scan into offset, a second pass writing
// partners), instead of the CPU's per-thread append and join (neighbor_list.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "silo/core/constants.hpp"
#include "silo/dem/contact_geometry.hpp"
#include "silo/dem/contact_model.hpp"
#include "silo/dem/contact_state.hpp"
#include "silo/dem/kaskas_drag.hpp"
#include "silo/dem/material.hpp"
#include "silo/dem/particles.hpp"
#include "silo/dem/periodic.hpp"
#include "silo/dem/spin_barrier.hpp"
#include "silo/dem/walls.hpp"

namespace silo::dem {

/// Software prefetching of the partners' data in the CPU backend's pair loop
/// (openmp_force_evaluator.cpp): kAuto turns it on when the arrays that loop reads per step
/// exceed a last-level cache (OpenMpForceEvaluator::kPrefetchWorkingSetBytes).
enum class PrefetchPolicy : std::uint8_t { kAuto, kAlways, kNever };

/// What stays fixed for a run: the force model and its parameters (from SimulationOptions).
struct ForceSettings {
  double time_step = 1e-6;  ///< dt [s] (the tangential spring's increment)
  Vec3 gravity;             ///< g [m/s^2] (buoyancy is -rho_f V g)
  CohesionChoice cohesion = CohesionChoice::kSjkr;
  RollingChoice rolling = RollingChoice::kNone;
  bool drag = false;  ///< Kaskas air drag, Eqs. (7)-(9)
  FluidOptions fluid;
  ContactSettings contact;
  PeriodicBox box;  ///< minimum-image separations along its periodic axes
  int threads = 1;  ///< OpenMP threads of Compute() (>= 1)
  PrefetchPolicy prefetch = PrefetchPolicy::kAuto;
  /// How long a thread spins at Compute()'s barrier before it sleeps [s] (spin_barrier.hpp).
  double barrier_spin = kDefaultBarrierSpin;
};

/// The state an evaluation reads, and the history it writes; the Simulation owns all of it.
struct ForceInputs {
  Particles& particles;    ///< reads positions, velocities, radii, masses, materials, ids
  ContactState& contacts;  ///< reads the lists, writes their history
  const Walls& walls;
  const MaterialTable& materials;
};

/// Contact counts and the largest overlap of the last evaluation.
struct ForceStatistics {
  std::size_t pair_contacts = 0;           ///< touching pairs
  std::size_t wall_contacts = 0;           ///< touching particle-wall contacts
  double max_overlap_fraction = 0.0;       ///< largest overlap / smaller radius [-]
  std::uint32_t max_overlap_particle = 0;  ///< its particle's id (meaningless when the max is 0)
  bool prefetching = false;                ///< software prefetching was on (PrefetchPolicy)
};

/// Calls visit.template operator()<ContactModel<C, R>, Drag, kPeriodic>() for the cohesion,
/// rolling, drag and periodic choices of `s`: an evaluator compiles its loop per combination and
/// keeps a pointer to the one picked, so disabled features cost nothing.
template <class Visitor>
void VisitForceModel(const ForceSettings& s, Visitor&& visit) {
  auto with_model = [&]<class M>() {
    if (s.box.Any()) {
      if (s.drag)
        visit.template operator()<M, KaskasDrag, true>();
      else
        visit.template operator()<M, NoDrag, true>();
    } else {
      if (s.drag)
        visit.template operator()<M, KaskasDrag, false>();
      else
        visit.template operator()<M, NoDrag, false>();
    }
  };
  auto with_rolling = [&]<class C>() {
    switch (s.rolling) {
      case RollingChoice::kNone:
        with_model.template operator()<ContactModel<C, NoRolling>>();
        break;
      case RollingChoice::kConstantTorque:
        with_model.template operator()<ContactModel<C, RollingConstantTorque>>();
        break;
      case RollingChoice::kElasticPlastic:
        with_model.template operator()<ContactModel<C, RollingElasticPlastic>>();
        break;
    }
  };
  switch (s.cohesion) {
    case CohesionChoice::kNone:
      with_rolling.template operator()<NoCohesion>();
      break;
    case CohesionChoice::kSjkr:
      with_rolling.template operator()<CohesionSjkr>();
      break;
    case CohesionChoice::kSjkr2:
      with_rolling.template operator()<CohesionSjkr2>();
      break;
  }
}

/// Particle i's walls (its entries of the wall list) with model M, shared by every CPU backend so
/// that they treat walls alike: each touching wall's force and torque are added to fi and ti,
/// its overlap / R_i raises *max_ratio (then *max_id = i's id), and it is counted; a wall no
/// longer touching loses its history. xi, vi, wi, ri, mi: i's position [m], velocity [m/s],
/// angular velocity [1/s], radius [m] and mass [kg]. Returns the touching walls.
template <class M>
inline std::size_t AddWallContacts(const ForceInputs& in, std::size_t i, const Vec3& xi,
                                   const Vec3& vi, const Vec3& wi, double ri, double mi,
                                   const ContactSettings& settings, double dt, Vec3& fi, Vec3& ti,
                                   double* max_ratio, std::uint32_t* max_id) {
  const Particles& p = in.particles;
  ContactList& wall_list = in.contacts.walls;
  std::size_t touching = 0;
  for (std::uint32_t e = wall_list.offset[i]; e < wall_list.offset[i + 1]; ++e) {
    const Wall& wall = in.walls[wall_list.partner[e]];
    double* h = wall_list.History(e);
    const WallProximity q = wall.Query(xi, ri);
    if (!q.near) {
      for (int c = 0; c < wall_list.history_size; ++c) h[c] = 0.0;
      continue;
    }
    ContactGeometry geo = MakeWallContact(q.normal, q.distance, ri, mi);
    geo.velocity_rel = vi;
    geo.omega_i = wi;
    const ContactResult res =
        M::Evaluate(geo, in.materials.Pair(p.material[i], wall.material()), settings, dt, h);
    fi += res.force;
    ti += res.torque_i;
    const double ratio = geo.overlap / ri;
    if (ratio > *max_ratio) {
      *max_ratio = ratio;
      *max_id = p.id[i];
    }
    ++touching;
  }
  return touching;
}

/// Adds the body forces of a particle of velocity vi [m/s] and radius ri [m] other than gravity:
/// air drag (Drag, Kaskas Eqs. (7)-(9)) and buoyancy -rho_f V g [N].
template <class Drag>
inline void AddBodyForces(const Vec3& vi, double ri, const FluidOptions& fluid, const Vec3& g,
                          Vec3& fi) {
  if constexpr (Drag::kEnabled) fi += Drag::Force(vi, 2.0 * ri, fluid);
  if (fluid.buoyancy) fi += (-fluid.density * 4.0 / 3.0 * kPi * ri * ri * ri) * g;
}

class ForceEvaluator {
 public:
  virtual ~ForceEvaluator() = default;
  /// Picks the contact model and the loop variant for `settings`.
  virtual void Configure(const ForceSettings& settings) = 0;
  /// Threads of Compute() (every thread of the region calls it).
  virtual int threads() const = 0;
  /// History doubles per contact entry of the picked model (ContactList::history_size).
  virtual int history_size() const = 0;
  /// After each list build or restore: work partition and buffers for the lists of `in`.
  virtual void Prepare(const ForceInputs& in) = 0;
  /// Thread t's share of the forces, into the evaluator's own buffers; ends with a barrier when
  /// it runs on more than one thread. Inside a parallel region of threads() threads, or of fewer
  /// (one thread then computes several threads' shares; the result is bitwise the same), or
  /// alone.
  virtual void Compute(int t, const ForceInputs& in) = 0;
  /// F and T of particles [begin, end) from the buffers (after every Compute() is done).
  virtual void Reduce(Particles& p, std::size_t begin, std::size_t end) = 0;
  virtual ForceStatistics Statistics() const = 0;
  /// Bytes held by buffers, partitions and batches.
  virtual std::size_t MemoryBytes() const = 0;
};

}  // namespace silo::dem
