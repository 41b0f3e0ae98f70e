// The coordinator of a DEM run (simulation.hpp): Initialize() validates and sets up the parts
// (list builder, force evaluator, watchdog), Step() advances by velocity Verlet (integrator.hpp)
// in one OpenMP parallel region per step, the sink removes escaped particles. The parts' own
// files: contact_list_builder.cpp, openmp_force_evaluator.cpp, stability_watchdog.cpp,
// simulation_checkpoint.cpp, simulation_diagnostics.cpp.
#include "silo/dem/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"
#include "silo/dem/integrator.hpp"
#include "silo/dem/openmp_force_evaluator.hpp"
#include "silo/dem/reference_force_evaluator.hpp"

namespace silo::dem {

bool RemovalOptions::IsValid(std::string* error) const {
  return Check(error, hi.x > lo.x && hi.y > lo.y && hi.z > lo.z, "removal.hi", "(box)",
               "must exceed removal.lo in x, y and z [m]") &&
         Check(error, check_interval >= 1, "removal.check_interval", check_interval,
               "must be >= 1 [steps]");
}

bool SimulationOptions::IsValid(std::string* error) const {
  return Check(error, time_step > 0.0, "time_step", time_step, "must be > 0 [s]") &&
         Check(error, std::isfinite(gravity.x + gravity.y + gravity.z), "gravity", "(vector)",
               "must be finite [m/s^2]") &&
         Check(error, skin >= 0.0, "skin", skin, "must be >= 0 [m] (0 = automatic)") &&
         Check(error, sort_interval >= 0, "sort_interval", sort_interval, "must be >= 0") &&
         Check(error, threads >= 1, "threads", threads, "must be >= 1") &&
         Check(error, barrier_spin >= 0.0 && barrier_spin <= kMaxBarrierSpin, "barrier_spin",
               barrier_spin, fmt::format("must lie in [0, {}] [s]", kMaxBarrierSpin).c_str()) &&
         Check(error, max_expected_speed > 0.0, "max_expected_speed", max_expected_speed,
               "must be > 0 [m/s]") &&
         fluid.IsValid(error) && watchdog.IsValid(error) && removal.IsValid(error) &&
         periodic.IsValid(error);
}

Simulation::Simulation(MaterialTable materials, SimulationOptions options)
    : materials_(std::move(materials)), options_(std::move(options)) {}

void Simulation::SetPairProperties(std::uint16_t a, std::uint16_t b,
                                   const PairProperties& properties) {
  materials_.SetPair(a, b, properties);
  materials_.Finalize();
}

void Simulation::Initialize() {
  RequireValid(options_);
  materials_.Finalize();
  walls_.Validate();
  for (std::size_t i = 0; i < particles_.size(); ++i)
    if (particles_.material[i] >= materials_.size())
      throw InvalidParameters(fmt::format("particle {}: material id {} is not in the table",
                                          particles_.id[i], particles_.material[i]));
  for (std::size_t w = 0; w < walls_.size(); ++w)
    if (walls_[w].material() >= materials_.size())
      throw InvalidParameters(
          fmt::format("wall {}: material id {} is not in the table", w, walls_[w].material()));
  time_step_report_ = ComputeTimeStepBounds(particles_, materials_, walls_,
                                            options_.max_expected_speed, options_.time_step);
  CheckTimeStep(time_step_report_, options_.force_time_step);

  double r_max = 0.0;
  for (double r : particles_.radius) r_max = std::max(r_max, r);
  const bool brute = options_.backend == ForceBackend::kBruteForce;
  skin_ = options_.skin > 0.0 ? options_.skin : 0.5 * r_max;
  if (brute) skin_ = 0.0;
  watchdog_.Configure(options_.watchdog,
                      options_.watchdog.speed_limit > 0.0 ? options_.watchdog.speed_limit
                                                          : 50.0 * options_.max_expected_speed,
                      options_.time_step);

  box_ = PeriodicBox(options_.periodic);
  if (brute)
    forces_ = std::make_unique<ReferenceForceEvaluator>();
  else
    forces_ = std::make_unique<OpenMpForceEvaluator>();
  forces_->Configure({options_.time_step, options_.gravity, options_.cohesion, options_.rolling,
                      options_.drag, options_.fluid, options_.contact, box_,
                      brute ? 1 : options_.threads, options_.prefetch, options_.barrier_spin});
  history_size_ = forces_->history_size();
  lists_.Configure(brute, options_.threads, history_size_, box_);
  lists_.CheckPeriodicBox(r_max, skin_);
  slots_.assign(static_cast<std::size_t>(forces_->threads()), StepSlot{});
  thread_adapter_.Reset(forces_->threads(), options_.adapt_threads);

  contacts_.Reset(history_size_);
  initialized_ = true;
  // Sorted at once where the grid's planes need strips (contact_list_builder.hpp, kIfStrips).
  Rebuild(options_.sort_interval > 0 ? SortRequest::kIfStrips : SortRequest::kNo);

  if (!options_.allow_initial_overlap) {
    const ContactList& pairs = contacts_.pairs;
    for (std::size_t i = 0; i < particles_.size(); ++i)
      for (std::uint32_t e = pairs.offset[i]; e < pairs.offset[i + 1]; ++e) {
        const std::uint32_t j = pairs.partner[e];
        const Vec3 d = Separation(i, j);
        const double overlap = particles_.radius[i] + particles_.radius[j] - Norm(d);
        if (overlap > 1e-9 * std::min(particles_.radius[i], particles_.radius[j]))
          throw InvalidParameters(
              fmt::format("initial particles {} and {} overlap by {:.4g} m: not allowed (set "
                          "allow_initial_overlap to accept overlapping input)",
                          particles_.id[i], particles_.id[j], overlap));
      }
  }
  ComputeForces();
  if (options_.watchdog.enabled) CheckStability();
  watchdog_.Remember(step_, time_, particles_);
}

void Simulation::Rebuild(SortRequest sort, const std::vector<std::uint8_t>* keep) {
  if (lists_.Build(particles_, walls_, skin_, sort, keep, contacts_)) ++stats_.sorts;
  ++stats_.rebuilds;
  forces_->Prepare(Inputs());
}

void Simulation::ComputeForces() {
  ForceEvaluator& forces = *forces_;
  const ForceInputs in = Inputs();
  const int nt = forces.threads();
  const std::size_t n = particles_.size();
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    // Ranges by the team OpenMP gave, which may hold fewer threads than asked (inside a caller's
    // parallel region, OMP_THREAD_LIMIT): the evaluator then runs several chunks per thread.
    const int t = omp_get_thread_num(), team = omp_get_num_threads();
    forces.Compute(t, in);
    forces.Reduce(particles_, n * t / team, n * (t + 1) / team);
  }
  FinishForces();
}

void Simulation::FinishForces() {
  const ForceStatistics f = forces_->Statistics();
  stats_.pair_contacts = f.pair_contacts;
  stats_.wall_contacts = f.wall_contacts;
  stats_.max_overlap_fraction = f.max_overlap_fraction;
  stats_.prefetching = f.prefetching;
  if (f.max_overlap_fraction > 0.0) stats_.max_overlap_particle = f.max_overlap_particle;
}

void Simulation::Step(std::int64_t steps) {
  if (!initialized_) throw Error("Simulation::Step called before Initialize()");
  Particles& p = particles_;
  ForceEvaluator& forces = *forces_;
  const ForceInputs in = Inputs();
  const double dt = options_.time_step;
  const Vec3 g = options_.gravity;
  const double half_skin2 = 0.25 * skin_ * skin_;
  const bool brute = options_.backend == ForceBackend::kBruteForce;
  auto needs_rebuild = [&](double max_d2) {  // NaN positions also force a rebuild
    return brute || !(max_d2 <= half_skin2) || walls_.revision() != contacts_.walls_revision;
  };
  // Over the threads' maxima one by one, not over their maximum: a NaN one (a NaN position)
  // must count, and a running maximum would drop it.
  auto any_needs_rebuild = [&](int threads) {
    for (int u = 0; u < threads; ++u)
      if (needs_rebuild(slots_[u].max_d2)) return true;
    return false;
  };
  std::vector<std::uint8_t> keep;  // the removal's mask at a list build
  for (std::int64_t s = 0; s < steps; ++s) {
    std::size_t n = p.size();  // fewer after a removal at this step's list build
    // The step's threads: the backend's count or, while it runs faster, one (thread_adapter.hpp;
    // the result is bitwise the same, the backend's chunks stay as they are).
    const int nt = thread_adapter_.Next();
    const double step_start = omp_get_wtime();
    const double* xb = contacts_.xb.data();
    const double* yb = contacts_.yb.data();
    const double* zb = contacts_.zb.data();
    // The watchdog's per-particle rules are scanned in the same pass as the half kick; only when
    // a particle fails does the serial CheckStability() run, which finds the same first failing
    // particle in index order and writes the message, as it did alone.
    const bool check = watchdog_.CheckDue(step_ + 1);
    // The threads the step's regions got: nt, or fewer where OpenMP gives fewer (inside a
    // caller's parallel region, OMP_THREAD_LIMIT, OMP_DYNAMIC). Every range is cut by the team
    // at hand, so that each particle is drifted and kicked exactly once either way; the
    // evaluator's chunks stay, so the result is bitwise that of nt threads.
    int team = 1;
    // Forces of thread t of `threads`, the sum of the buffers and the half kick over
    // [n t/threads, n (t+1)/threads).
    auto forces_and_kick = [&](int t, int threads) {
      forces.Compute(t, in);
      // In blocks that stay in L1 between the sum of the buffers and the kick.
      constexpr std::size_t kBlock = 1024;
      bool unstable = false;
      for (std::size_t b = n * t / threads, e = n * (t + 1) / threads; b < e; b += kBlock) {
        const std::size_t block_end = std::min(e, b + kBlock);
        forces.Reduce(p, b, block_end);
        Kick(p, b, block_end, dt, g);
        unstable = unstable || (check && watchdog_.AnyUnstable(p, b, block_end, skin_));
      }
      slots_[t].unstable = unstable;
      if (t == 0) team = threads;  // the team whose slots hold the watchdog's flags
    };
    // One parallel region per step when the lists hold: drift, a barrier for the common rebuild
    // decision, forces, a barrier, sum of the buffers and half kick on the same particle ranges,
    // and a last barrier before the region's end. The three are SpinBarriers (spin_barrier.hpp).
    // The last one lets the threads meet without sleeping, and then thread 0 still has the
    // rebuild flag to set, so that the worker usually reaches the region's join first. Under
    // OMP_WAIT_POLICY=passive, a thread 0 that gets there first sleeps and must be woken (bench
    // packing, 20,000, two threads: +2.5-3 % with it; docs/dem.md, thirteenth pass). Only a
    // rebuild (rare) leaves the region and runs in between.
    bool rebuild = false;
    if (nt == 1) {
      rebuild = needs_rebuild(KickDrift(p, 0, n, dt, g, xb, yb, zb));
      if (!rebuild) forces_and_kick(0, 1);
    } else {
#pragma omp parallel num_threads(nt)
      {
        const int t = omp_get_thread_num(), tn = omp_get_num_threads();
        slots_[t].max_d2 = KickDrift(p, n * t / tn, n * (t + 1) / tn, dt, g, xb, yb, zb);
        step_barrier_.Wait(tn, options_.barrier_spin);
        if (!any_needs_rebuild(tn)) forces_and_kick(t, tn);
        step_barrier_.Wait(tn, options_.barrier_spin);
        if (t == 0) rebuild = any_needs_rebuild(tn);
      }
    }
    if (rebuild) {
      // A non-finite position must stop the run here: binning it into cells is undefined.
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(p.x[i] + p.y[i] + p.z[i]))
          watchdog_.Fail(p, i, step_, time_, "position is NaN or Inf",
                         "numerical instability: the time step is too large for the stiffness, "
                         "or invalid input");
      const SortRequest sort =
          options_.sort_interval > 0 && (stats_.rebuilds + 1) % options_.sort_interval == 0
              ? SortRequest::kYes
              : SortRequest::kNo;
      // Particles that have left the removal box go with this build, which the lists need anyway
      // (RemovalOptions::check_interval).
      const bool remove = options_.removal.enabled && MarkEscaped(keep) > 0;
      Rebuild(sort, remove ? &keep : nullptr);
      n = p.size();
#pragma omp parallel num_threads(nt) if (nt > 1)
      forces_and_kick(omp_get_thread_num(), omp_get_num_threads());
    }
    FinishForces();
    thread_adapter_.Record(omp_get_wtime() - step_start, rebuild);
    stats_.step_threads = team;
    stats_.thread_switches = thread_adapter_.switches();
    stats_.one_thread_steps = thread_adapter_.one_thread_steps();
    bool unstable = false;
    for (int u = 0; u < team; ++u) unstable = unstable || slots_[u].unstable;
    ++step_;
    time_ += dt;
    if (check && (unstable || stats_.max_overlap_fraction > options_.watchdog.max_overlap_fraction))
      CheckStability();
    if (options_.removal.enabled && step_ % options_.removal.check_interval == 0) RemoveEscaped();
    if (watchdog_.SnapshotDue(step_)) watchdog_.Remember(step_, time_, p);
  }
}

void Simulation::RemoveEscaped() {
  std::vector<std::uint8_t> keep;
  if (MarkEscaped(keep) > 0) Rebuild(SortRequest::kNo, &keep);
}

std::size_t Simulation::MarkEscaped(std::vector<std::uint8_t>& keep) {
  Particles& p = particles_;
  const Vec3& lo = options_.removal.lo;
  const Vec3& hi = options_.removal.hi;
  keep.assign(p.size(), 1);
  std::size_t removed = 0;
  const bool px = box_.Periodic(0), py = box_.Periodic(1), pz = box_.Periodic(2);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool inside = (px || (p.x[i] >= lo.x && p.x[i] <= hi.x)) &&
                        (py || (p.y[i] >= lo.y && p.y[i] <= hi.y)) &&
                        (pz || (p.z[i] >= lo.z && p.z[i] <= hi.z));
    if (!inside) {
      keep[i] = 0;
      ++removed;
      stats_.removed_mass += p.mass[i];
    }
  }
  stats_.removed_particles += static_cast<std::int64_t>(removed);
  return removed;
}

}  // namespace silo::dem
