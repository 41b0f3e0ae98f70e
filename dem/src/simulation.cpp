#include "silo/dem/simulation.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"
#include "silo/dem/integrator.hpp"
#include "silo/dem/pair_batch.hpp"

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
  skin_ = options_.skin > 0.0 ? options_.skin : 0.5 * r_max;
  if (options_.backend == ForceBackend::kBruteForce) skin_ = 0.0;
  speed_limit_ = options_.watchdog.speed_limit > 0.0 ? options_.watchdog.speed_limit
                                                     : 50.0 * options_.max_expected_speed;

  box_ = PeriodicBox(options_.periodic);
  CheckPeriodicBox(r_max);

  PickForceKernel();
  pairs_ = ContactList{};
  wall_list_ = ContactList{};
  pairs_.history_size = wall_list_.history_size = history_size_;
  initialized_ = true;
  Rebuild(false);

  if (!options_.allow_initial_overlap) {
    for (std::size_t i = 0; i < particles_.size(); ++i)
      for (std::uint32_t e = pairs_.offset[i]; e < pairs_.offset[i + 1]; ++e) {
        const std::uint32_t j = pairs_.partner[e];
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
  if (!options_.watchdog.failure_dump_path.empty()) {
    last_good_ = {step_, time_, particles_};
    have_snapshot_ = true;
  }
}

void Simulation::CheckPeriodicBox(double r_max) const {
  static const char* const kAxis[3] = {"x", "y", "z"};
  const double reach = 2.0 * r_max + skin_;  // largest diameter + skin: the list's cutoff
  for (int d = 0; d < 3; ++d) {
    if (!box_.Periodic(d)) continue;
    const double length = box_.length[d];
    if (!(length > 2.0 * reach))
      throw InvalidParameters(
          fmt::format("periodic.{0}: box length {1:.6g} m (hi - lo) must exceed 2 x (largest "
                      "diameter {2:.6g} m "
                      "+ skin {3:.6g} m) = {4:.6g} m, so that the minimum image is unique",
                      kAxis[d], length, 2.0 * r_max, skin_, 2.0 * reach));
    if (length < 3.0 * reach)
      throw InvalidParameters(fmt::format(
          "periodic.{0}: box length {1:.6g} m (hi - lo) must hold at least 3 cells of the "
          "neighbour list, i.e. be >= 3 x (largest diameter {2:.6g} m + skin {3:.6g} m) = {4:.6g} "
          "m",
          kAxis[d], length, 2.0 * r_max, skin_, 3.0 * reach));
  }
}

void Simulation::WrapPositions() {
  Particles& p = particles_;
  std::vector<double>* c[3] = {&p.x, &p.y, &p.z};
  for (int d = 0; d < 3; ++d)
    if (box_.Periodic(d))
      for (double& v : *c[d]) v = box_.Wrap(v, d);
}

void Simulation::UpdatePartition() {
  const int nt = ForceThreads();
  // One chunk of owners per thread, on that thread. Tried: 4 chunks per thread handed out
  // dynamically (deterministic too: a chunk's sums do not depend on its thread), so that a
  // thread slowed by another process would take fewer; on this 2-core machine two threads then
  // ran slower (bench packing, 20,000: 1.00e7-1.03e7 against 1.2e7 particle-steps/s), and no
  // faster with a competing process, so it was not kept.
  const int t = nt;
  const std::size_t n = particles_.size();
  partition_.assign(static_cast<std::size_t>(t) + 1, n);
  partition_[0] = 0;
  // Balance owners by work: list entries plus one per particle (body forces, walls).
  const double total = static_cast<double>(pairs_.entries() + n);
  std::size_t i = 0;
  for (int k = 1; k < t; ++k) {
    const double target = total * k / t;
    while (i < n && static_cast<double>(pairs_.offset[i] + i) < target) ++i;
    partition_[k] = i;
  }
  // Each chunk gets a buffer over the indices its owners and their partners span (cell order
  // keeps partners near their owners), not over all n particles.
  window_.assign(static_cast<std::size_t>(t), 0);
  buffers_.resize(static_cast<std::size_t>(t));
  for (int k = 0; k < t; ++k) {
    std::size_t lo = partition_[k], hi = partition_[k + 1];
    for (std::uint32_t e = pairs_.offset[partition_[k]]; e < pairs_.offset[partition_[k + 1]];
         ++e) {
      lo = std::min<std::size_t>(lo, pairs_.partner[e]);
      hi = std::max<std::size_t>(hi, pairs_.partner[e] + std::size_t{1});
    }
    window_[k] = lo;
    buffers_[k] = std::vector<double>(6 * (hi - lo), 0.0);  // exact size: no old capacity
  }
  slots_.resize(static_cast<std::size_t>(t));
  // 128 contacts: the batch's 17 columns (18 kB) stay in L1 from the gather through the kernel
  // to the sums. At 512 (70 kB) they did not: callgrind, bench packing, 20,000 particles, 20
  // steps: L1 read misses 14.8e6 -> 8.3e6, write misses 7.5e6 -> 1.4e6, instructions +0.4 %.
  constexpr std::size_t kBatchContacts = 128;
  if (batches_.size() < static_cast<std::size_t>(nt))
    batches_.resize(static_cast<std::size_t>(nt), ForceBatch{PairBatch(kBatchContacts), {}});
  const Particles& p = particles_;
  uniform_ = std::all_of(p.material.begin(), p.material.end(),
                         [&](std::uint16_t m) { return m == p.material[0]; });
}

std::vector<std::uint32_t> Simulation::PairKeys(const ContactList& list,
                                                const std::vector<std::uint32_t>& ids) {
  std::vector<std::uint32_t> keys(list.entries());
  for (std::size_t e = 0; e < keys.size(); ++e) keys[e] = ids[list.partner[e]];
  return keys;
}

void Simulation::ReleaseKeys() {
  std::vector<std::uint32_t>().swap(pairs_.key);
  std::vector<std::uint32_t>().swap(wall_list_.key);
  std::vector<std::int32_t>().swap(index_of_id_);
}

void Simulation::Rebuild(bool sort, const std::vector<std::uint8_t>* keep) {
  Particles& p = particles_;
  // Map persistent id -> index in the current (old) lists, then remove and re-sort.
  index_of_id_.assign(p.next_id, -1);
  for (std::size_t i = 0; i < pairs_.owners() && i < p.size(); ++i)
    index_of_id_[p.id[i]] = static_cast<std::int32_t>(i);
  // Keys exist only during a build (TransferHistory matches by them): between builds they are
  // the partners' ids and wall indices, restored here from the indices before these change.
  pairs_.key = PairKeys(pairs_, p.id);
  wall_list_.key = wall_list_.partner;
  if (keep != nullptr) p.Compact(*keep);
  p.ShrinkToFit();  // spare capacity of Add() and Compact(): up to half the particle memory
  // Into the periodic box before binning; the lists keep their keys, so history is untouched.
  if (box_.Any()) WrapPositions();
  ContactList old_pairs = std::move(pairs_);
  ContactList old_walls = std::move(wall_list_);
  pairs_ = ContactList{};
  wall_list_ = ContactList{};
  pairs_.history_size = wall_list_.history_size = history_size_;

  double r_max = 0.0;
  for (double r : p.radius) r_max = std::max(r_max, r);
  if (options_.backend == ForceBackend::kBruteForce) {
    BuildPairListBruteForce(p, 0.0, pairs_, box_);
    BuildWallList(p, walls_, 0.0, wall_list_);
  } else {
    cells_.Build(p, 2.0 * r_max + skin_, box_);
    if (sort && p.size() > 1) {
      p.Permute(cells_.CellOrder());
      cells_.Build(p, 2.0 * r_max + skin_, box_);
      ++stats_.sorts;
    }
    cells_.BuildPairList(p, skin_, options_.threads, pairs_);
    BuildWallList(p, walls_, skin_, wall_list_, options_.threads);
  }
  const int nt = options_.backend == ForceBackend::kBruteForce ? 1 : options_.threads;
  if (old_pairs.owners() > 0) TransferHistory(old_pairs, index_of_id_, p.id, pairs_, nt);
  if (old_walls.owners() > 0) TransferHistory(old_walls, index_of_id_, p.id, wall_list_, nt);
  ReleaseKeys();
  xb_ = p.x;
  yb_ = p.y;
  zb_ = p.z;
  walls_revision_ = walls_.revision();
  ++stats_.rebuilds;
  UpdatePartition();
}

void Simulation::Step(std::int64_t steps) {
  if (!initialized_) throw Error("Simulation::Step called before Initialize()");
  Particles& p = particles_;
  const double dt = options_.time_step;
  const Vec3 g = options_.gravity;
  const double half_skin2 = 0.25 * skin_ * skin_;
  const bool brute = options_.backend == ForceBackend::kBruteForce;
  auto needs_rebuild = [&](double max_d2) {  // NaN positions also force a rebuild
    return brute || !(max_d2 <= half_skin2) || walls_.revision() != walls_revision_;
  };
  for (std::int64_t s = 0; s < steps; ++s) {
    const std::size_t n = p.size();
    const int nt = ForceThreads();
    // The watchdog's per-particle rules are scanned in the same pass as the half kick; only when
    // a particle fails does the serial CheckStability() run, which finds the same first failing
    // particle in index order and writes the message, as it did alone.
    const bool check =
        options_.watchdog.enabled && (step_ + 1) % options_.watchdog.check_interval == 0;
    // Forces of thread t, the sum of the buffers and the half kick over [n t/nt, n (t+1)/nt).
    auto forces_and_kick = [&](int t) {
      ForcesOnChunks(t);
      // In blocks that stay in L1 between the sum of the buffers and the kick.
      constexpr std::size_t kBlock = 1024;
      bool unstable = false;
      for (std::size_t b = n * t / nt, e = n * (t + 1) / nt; b < e; b += kBlock) {
        const std::size_t block_end = std::min(e, b + kBlock);
        ReduceForces(b, block_end);
        Kick(p, b, block_end, dt, g);
        unstable = unstable || (check && AnyUnstable(b, block_end));
      }
      slots_[t].unstable = unstable;
    };
    // One parallel region per step when the lists hold: drift, one barrier for the common
    // rebuild decision, forces, one barrier, sum of the buffers and half kick on the same
    // particle ranges. Only a rebuild (rare) leaves the region and runs in between.
    bool rebuild = false;
    if (nt == 1) {
      rebuild = needs_rebuild(KickDrift(p, 0, n, dt, g, xb_.data(), yb_.data(), zb_.data()));
      if (!rebuild) forces_and_kick(0);
    } else {
#pragma omp parallel num_threads(nt)
      {
        const int t = omp_get_thread_num();
        slots_[t].max_d2 =
            KickDrift(p, n * t / nt, n * (t + 1) / nt, dt, g, xb_.data(), yb_.data(), zb_.data());
#pragma omp barrier
        double max_d2 = 0.0;
        for (int u = 0; u < nt; ++u) max_d2 = std::max(max_d2, slots_[u].max_d2);
        if (!needs_rebuild(max_d2)) forces_and_kick(t);
      }
      double max_d2 = 0.0;
      for (int u = 0; u < nt; ++u) max_d2 = std::max(max_d2, slots_[u].max_d2);
      rebuild = needs_rebuild(max_d2);
    }
    if (rebuild) {
      // A non-finite position must stop the run here: binning it into cells is undefined.
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(p.x[i] + p.y[i] + p.z[i]))
          Fail("position is NaN or Inf", i,
               "numerical instability: the time step is too large for the stiffness, or invalid "
               "input");
      const bool sort =
          options_.sort_interval > 0 && (stats_.rebuilds + 1) % options_.sort_interval == 0;
      Rebuild(sort);
#pragma omp parallel num_threads(nt) if (nt > 1)
      forces_and_kick(omp_get_thread_num());
    }
    FinishForces();
    bool unstable = false;
    for (int u = 0; u < nt; ++u) unstable = unstable || slots_[u].unstable;
    ++step_;
    time_ += dt;
    if (check && (unstable || stats_.max_overlap_fraction > options_.watchdog.max_overlap_fraction))
      CheckStability();
    if (options_.removal.enabled && step_ % options_.removal.check_interval == 0) RemoveEscaped();
    if (!options_.watchdog.failure_dump_path.empty() &&
        step_ % options_.watchdog.snapshot_interval == 0) {
      last_good_.step = step_;
      last_good_.time = time_;
      last_good_.particles = p;
      have_snapshot_ = true;
    }
  }
}

void Simulation::RemoveEscaped() {
  Particles& p = particles_;
  const Vec3& lo = options_.removal.lo;
  const Vec3& hi = options_.removal.hi;
  std::vector<std::uint8_t> keep(p.size(), 1);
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
  if (removed == 0) return;
  stats_.removed_particles += static_cast<std::int64_t>(removed);
  Rebuild(false, &keep);
}

void Simulation::Fail(const std::string& what, std::size_t index, const std::string& cause) {
  const std::uint32_t id = index < particles_.size() ? particles_.id[index] : 0;
  std::string message = fmt::format(
      "DEM stopped at step {} (t = {:.6g} s), particle {}: {}. "
      "Likely cause: {}.",
      step_, time_, id, what, cause);
  if (!options_.watchdog.failure_dump_path.empty() && have_snapshot_) {
    WriteSnapshotCsv(last_good_, options_.watchdog.failure_dump_path);
    message += fmt::format(" Last good state (step {}) written to {}.", last_good_.step,
                           options_.watchdog.failure_dump_path);
  }
  throw StabilityError(message, step_, id);
}

bool Simulation::AnyUnstable(std::size_t begin, std::size_t end) const {
  // The three per-particle rules of CheckStability(), as the same expressions.
  const Particles& p = particles_;
  const double dt = options_.time_step;
  const double limit2 = speed_limit_ * speed_limit_;
  for (std::size_t i = begin; i < end; ++i) {
    const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    const double sum = p.x[i] + p.y[i] + p.z[i] + v2 + p.wx[i] + p.wy[i] + p.wz[i];
    if (!std::isfinite(sum) || (skin_ > 0.0 && v2 * dt * dt > skin_ * skin_) || v2 > limit2)
      return true;
  }
  return false;
}

void Simulation::CheckStability() {
  const Particles& p = particles_;
  const double dt = options_.time_step;
  const double limit2 = speed_limit_ * speed_limit_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    const double sum = p.x[i] + p.y[i] + p.z[i] + v2 + p.wx[i] + p.wy[i] + p.wz[i];
    if (!std::isfinite(sum))
      Fail("position or velocity is NaN or Inf", i,
           "numerical instability: the time step is too large for the stiffness, or invalid input");
    if (skin_ > 0.0 && v2 * dt * dt > skin_ * skin_)
      Fail(fmt::format("moves {:.4g} m in one step, more than the neighbour skin {:.4g} m",
                       std::sqrt(v2) * dt, skin_),
           i,
           "time step too large for the particle speed, or a particle ejected by an instability");
    if (v2 > limit2)
      Fail(fmt::format("speed {:.4g} m/s exceeds the limit {:.4g} m/s (energy blow-up)",
                       std::sqrt(v2), speed_limit_),
           i, "unstable integration (time step too large) or overlapping input releasing energy");
  }
  if (stats_.max_overlap_fraction > options_.watchdog.max_overlap_fraction) {
    std::size_t index = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.id[i] == stats_.max_overlap_particle) index = i;
    Fail(fmt::format("overlap of {:.3g} % of the radius exceeds the allowed {:.3g} %",
                     100.0 * stats_.max_overlap_fraction,
                     100.0 * options_.watchdog.max_overlap_fraction),
         index,
         "time step too large, or stiffness too low for the load or the cohesion (k A exceeds "
         "what the Hertz spring holds at small overlap)");
  }
}

double Simulation::ElasticEnergy() const {
  const Particles& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = pairs_.offset[i]; k < pairs_.offset[i + 1]; ++k) {
      const std::uint32_t j = pairs_.partner[k];
      const double r = Norm(Separation(i, j));
      const double overlap = p.radius[i] + p.radius[j] - r;
      if (overlap <= 0.0) continue;
      const double reff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
      e += NormalHertzTsuji::ElasticEnergy(
          overlap, reff, materials_.Pair(p.material[i], p.material[j]).youngs_eff);
    }
    for (std::uint32_t k = wall_list_.offset[i]; k < wall_list_.offset[i + 1]; ++k) {
      const Wall& w = walls_[wall_list_.partner[k]];
      const WallProximity q = w.Query(p.Position(i), p.radius[i]);
      if (!q.near) continue;
      e += NormalHertzTsuji::ElasticEnergy(p.radius[i] - q.distance, p.radius[i],
                                           materials_.Pair(p.material[i], w.material()).youngs_eff);
    }
  }
  return e;
}

double Simulation::GravitationalEnergy() const {
  const Particles& p = particles_;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) e -= p.mass[i] * Dot(options_.gravity, p.Position(i));
  return e;
}

std::vector<std::array<std::uint32_t, 2>> Simulation::TouchingContacts() const {
  const Particles& p = particles_;
  std::vector<std::array<std::uint32_t, 2>> out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::uint32_t k = pairs_.offset[i]; k < pairs_.offset[i + 1]; ++k) {
      const std::uint32_t j = pairs_.partner[k];
      if (Norm(Separation(i, j)) < p.radius[i] + p.radius[j])
        out.push_back({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j])});
    }
    for (std::uint32_t k = wall_list_.offset[i]; k < wall_list_.offset[i + 1]; ++k)
      if (walls_[wall_list_.partner[k]].Query(p.Position(i), p.radius[i]).near)
        out.push_back({p.id[i], 0xFFFF0000u + wall_list_.partner[k]});
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::size_t Simulation::MemoryBytes() const {
  std::size_t b = particles_.MemoryBytes() + pairs_.MemoryBytes() + wall_list_.MemoryBytes() +
                  cells_.MemoryBytes() + (xb_.capacity() + yb_.capacity() + zb_.capacity()) * 8 +
                  index_of_id_.capacity() * 4 + (partition_.capacity() + window_.capacity()) * 8 +
                  slots_.capacity() * sizeof(ThreadSlot);
  for (const auto& buf : buffers_) b += buf.capacity() * 8;
  for (const auto& fb : batches_) b += fb.pairs.MemoryBytes() + fb.owner_end.capacity() * 4;
  if (!options_.watchdog.failure_dump_path.empty()) b += last_good_.particles.MemoryBytes();
  return b;
}

void Simulation::WriteState(const std::string& path) const {
  WriteSnapshotCsv({step_, time_, particles_}, path);
}

}  // namespace silo::dem

namespace silo::dem {

namespace {
std::vector<double*> DoubleArrays(Particles& p) {
  return {p.x.data(),      p.y.data(),    p.z.data(),        p.vx.data(),         p.vy.data(),
          p.vz.data(),     p.wx.data(),   p.wy.data(),       p.wz.data(),         p.fx.data(),
          p.fy.data(),     p.fz.data(),   p.tx.data(),       p.ty.data(),         p.tz.data(),
          p.radius.data(), p.mass.data(), p.inv_mass.data(), p.inv_inertia.data()};
}
constexpr int kDoubleArrays = 19;

void SaveList(CheckpointFile& f, const std::string& name, const ContactList& l,
              const std::vector<std::uint32_t>& keys) {
  f.PutU32(name + ".offset", l.offset);
  f.PutU32(name + ".partner", l.partner);
  f.PutU32(name + ".key", keys);
  f.PutDoubles(name + ".history", l.history);
}

const char* const kArrayNames[kDoubleArrays] = {
    "x",  "y",  "z",  "vx", "vy", "vz",     "wx",   "wy",       "wz",         "fx",
    "fy", "fz", "tx", "ty", "tz", "radius", "mass", "inv_mass", "inv_inertia"};

// Content checks of a state read from disk, before any of it is used: each rule one line naming
// the section, the entry and the rule (CheckpointError). Nothing here runs in a parallel region.
class StateCheck {
 public:
  explicit StateCheck(const CheckpointFile& f)
      : source_(f.source().empty() ? std::string("(in memory)") : f.source()) {}
  void That(bool ok, const std::string& section, const std::string& rule) const {
    if (!ok) throw CheckpointError(source_, section, ": " + rule);
  }
  /// Every element of `values` [begin, end) satisfies `ok`; else names the first that does not.
  template <class T, class Pred>
  void Each(const std::vector<T>& values, std::size_t begin, std::size_t end,
            const std::string& section, Pred ok, const std::string& rule) const {
    for (std::size_t i = begin; i < end; ++i)
      if (!ok(values[i]))
        throw CheckpointError(source_, section,
                              fmt::format(" [{}] = {}: {}", i - begin, values[i], rule));
  }
  template <class T, class Pred>
  void Each(const std::vector<T>& values, const std::string& section, Pred ok,
            const std::string& rule) const {
    Each(values, 0, values.size(), section, ok, rule);
  }

 private:
  std::string source_;
};

bool Finite(double v) { return std::isfinite(v); }

// A contact list in compressed-row form as Rebuild() leaves it: `owners` + 1 non-decreasing
// offsets from 0 to the entry count, partners below `partner_limit` (never the owner itself for
// pairs), each key the partner's persistent key, finite history.
ContactList RestoreList(const CheckpointFile& f, const StateCheck& check, const std::string& name,
                        int history_size, std::size_t owners, bool pairs,
                        const std::vector<std::uint32_t>& ids, std::size_t walls) {
  ContactList l;
  l.history_size = history_size;
  l.offset = f.U32(name + ".offset");
  l.partner = f.U32(name + ".partner");
  l.key = f.U32(name + ".key");
  l.history = f.Doubles(name + ".history");
  check.That(
      l.offset.size() == owners + 1, name + ".offset",
      fmt::format("{} offsets for {} particles: must be particles + 1", l.offset.size(), owners));
  check.That(l.offset.front() == 0, name + ".offset",
             fmt::format("[0] = {}: must be 0", l.offset.front()));
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
    check.That(l.offset[i] <= l.offset[i + 1], name + ".offset",
               fmt::format("[{}] = {} > [{}] = {}: offsets must be non-decreasing", i, l.offset[i],
                           i + 1, l.offset[i + 1]));
  check.That(l.offset.back() == l.partner.size(), name + ".offset",
             fmt::format("last = {}: must equal the {} entries of {}.partner", l.offset.back(),
                         l.partner.size(), name));
  check.That(l.key.size() == l.partner.size(), name + ".key",
             fmt::format("{} keys for {} partners: must be equal", l.key.size(), l.partner.size()));
  check.That(l.history.size() == l.partner.size() * static_cast<std::size_t>(history_size),
             name + ".history",
             fmt::format("{} values for {} entries: must be {} per entry", l.history.size(),
                         l.partner.size(), history_size));
  const std::size_t limit = pairs ? owners : walls;
  check.Each(
      l.partner, name + ".partner", [&](std::uint32_t j) { return j < limit; },
      fmt::format("must be < {} ({})", limit, pairs ? "particles" : "walls"));
  for (std::size_t i = 0; i < owners; ++i)
    for (std::uint32_t e = l.offset[i]; e < l.offset[i + 1]; ++e) {
      const std::uint32_t j = l.partner[e];
      check.That(!pairs || j != i, name + ".partner",
                 fmt::format("[{}] = {}: a particle cannot touch itself", e, j));
      const std::uint32_t expected = pairs ? ids[j] : j;
      check.That(l.key[e] == expected, name + ".key",
                 fmt::format("[{}] = {}: must be the partner's {} {}", e, l.key[e],
                             pairs ? "id" : "wall index", expected));
    }
  check.Each(l.history, name + ".history", Finite, "must be finite");
  return l;
}
}  // namespace

namespace {
// The slots of the positional "dem.counters" and "dem.scalars" sections of a checkpoint, named
// once for SaveState and RestoreState (issue 15): the format is today's, so every checkpoint
// written before the names reads the same.
enum Counter : std::size_t {
  kCounterParticles,
  kCounterNextId,
  kCounterStep,
  kCounterRebuilds,
  kCounterSorts,
  kCounterRemoved,
  kCounterPairContacts,
  kCounterWallContacts,
  kCounterMaxOverlapParticle,
  kCounterHistorySize,
  kCounterMaterials,
  kCounterWalls,
  kCounters
};
enum Scalar : std::size_t {
  kScalarTime,
  kScalarRemovedMass,
  kScalarMaxOverlapFraction,
  kScalarSkin,
  kScalars
};
}  // namespace

void Simulation::SaveState(CheckpointFile& f) const {
  if (!initialized_) throw Error("Simulation::SaveState called before Initialize()");
  Particles& p = const_cast<Particles&>(particles_);  // read-only use of the array pointers
  const std::size_t n = p.size();
  std::vector<double> arrays;
  arrays.reserve(kDoubleArrays * n);
  for (double* a : DoubleArrays(p)) arrays.insert(arrays.end(), a, a + n);
  f.PutDoubles("dem.particles.arrays", arrays);
  f.PutU32("dem.particles.id", p.id);
  f.PutU32("dem.particles.material",
           std::vector<std::uint32_t>(p.material.begin(), p.material.end()));
  std::vector<std::uint64_t> counters(kCounters);
  counters[kCounterParticles] = n;
  counters[kCounterNextId] = p.next_id;
  counters[kCounterStep] = static_cast<std::uint64_t>(step_);
  counters[kCounterRebuilds] = static_cast<std::uint64_t>(stats_.rebuilds);
  counters[kCounterSorts] = static_cast<std::uint64_t>(stats_.sorts);
  counters[kCounterRemoved] = static_cast<std::uint64_t>(stats_.removed_particles);
  counters[kCounterPairContacts] = stats_.pair_contacts;
  counters[kCounterWallContacts] = stats_.wall_contacts;
  counters[kCounterMaxOverlapParticle] = stats_.max_overlap_particle;
  counters[kCounterHistorySize] = static_cast<std::uint64_t>(history_size_);
  counters[kCounterMaterials] = materials_.size();
  counters[kCounterWalls] = walls_.size();
  f.PutU64("dem.counters", counters);
  std::vector<double> scalars(kScalars);
  scalars[kScalarTime] = time_;
  scalars[kScalarRemovedMass] = stats_.removed_mass;
  scalars[kScalarMaxOverlapFraction] = stats_.max_overlap_fraction;
  scalars[kScalarSkin] = skin_;
  f.PutDoubles("dem.scalars", scalars);
  std::vector<double> xb;
  for (const auto* a : {&xb_, &yb_, &zb_}) xb.insert(xb.end(), a->begin(), a->end());
  f.PutDoubles("dem.build_positions", xb);
  f.PutU32("dem.wall_flags", walls_.Flags());
  // Only a periodic run writes its box (a bounded run's checkpoint is unchanged), so a restore
  // into a setup with another box is refused.
  if (box_.Any())
    f.PutDoubles("dem.periodic", std::vector<double>{box_.lo[0], box_.length[0], box_.lo[1],
                                                     box_.length[1], box_.lo[2], box_.length[2]});
  // The format keeps the keys the lists drop between builds (partner ids, wall indices).
  SaveList(f, "dem.pairs", pairs_, PairKeys(pairs_, particles_.id));
  SaveList(f, "dem.walls", wall_list_, wall_list_.partner);
}

void Simulation::RestoreState(const CheckpointFile& f) {
  if (!initialized_) throw Error("Simulation::RestoreState called before Initialize()");
  // Everything is read and checked first; the simulation changes only once all of it passed.
  const StateCheck check(f);
  const auto c = f.U64("dem.counters");
  check.That(c.size() == kCounters, "dem.counters",
             fmt::format("{} values: must be {}", c.size(), std::size_t(kCounters)));
  if (c[kCounterHistorySize] != static_cast<std::uint64_t>(history_size_) ||
      c[kCounterMaterials] != materials_.size() || c[kCounterWalls] != walls_.size())
    throw Error(
        "DEM checkpoint: written for a different contact model, material table or wall "
        "set");
  const std::vector<double> box =
      box_.Any() ? std::vector<double>{box_.lo[0],     box_.length[0], box_.lo[1],
                                       box_.length[1], box_.lo[2],     box_.length[2]}
                 : std::vector<double>{};
  if ((f.Has("dem.periodic") ? f.Doubles("dem.periodic") : std::vector<double>{}) != box)
    throw Error("DEM checkpoint: written for different periodic boundaries");
  constexpr std::uint64_t kMaxIndex = std::numeric_limits<std::int32_t>::max();
  constexpr std::uint64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
  check.That(c[kCounterParticles] <= kMaxIndex, "dem.counters",
             fmt::format("particles = {}: must be < 2^31", c[kCounterParticles]));
  const std::size_t n = c[kCounterParticles];
  check.That(c[kCounterRemoved] <= kMaxIndex, "dem.counters",
             fmt::format("removed particles = {}: must be < 2^31", c[kCounterRemoved]));
  check.That(
      c[kCounterNextId] <= n + c[kCounterRemoved], "dem.counters",
      fmt::format("next id = {}: must be <= particles {} + removed {} (ids are handed out once)",
                  c[kCounterNextId], n, c[kCounterRemoved]));
  for (std::size_t k : {kCounterStep, kCounterRebuilds, kCounterSorts})
    check.That(c[k] <= kMaxCount, "dem.counters",
               fmt::format("[{}] = {}: must be < 2^63", k, c[k]));
  check.That(
      c[kCounterMaxOverlapParticle] <= std::numeric_limits<std::uint32_t>::max(), "dem.counters",
      fmt::format("max overlap particle = {}: must be a 32-bit id", c[kCounterMaxOverlapParticle]));
  const auto arrays = f.Doubles("dem.particles.arrays");
  const auto ids = f.U32("dem.particles.id");
  const auto mats = f.U32("dem.particles.material");
  const auto xb = f.Doubles("dem.build_positions");
  check.That(arrays.size() == kDoubleArrays * n, "dem.particles.arrays",
             fmt::format("{} values: must be {} x {} particles", arrays.size(), kDoubleArrays, n));
  check.That(ids.size() == n, "dem.particles.id",
             fmt::format("{} ids for {} particles", ids.size(), n));
  check.That(mats.size() == n, "dem.particles.material",
             fmt::format("{} materials for {} particles", mats.size(), n));
  check.That(xb.size() == 3 * n, "dem.build_positions",
             fmt::format("{} values: must be 3 x {} particles", xb.size(), n));
  const std::uint64_t next_id = c[kCounterNextId];
  check.Each(
      ids, "dem.particles.id", [&](std::uint32_t id) { return id < next_id; },
      fmt::format("must be < the next id {}", next_id));
  {
    std::vector<std::uint32_t> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    check.That(
        dup == sorted.end(), "dem.particles.id",
        fmt::format("id {} appears twice: ids must be unique", dup == sorted.end() ? 0u : *dup));
  }
  check.Each(
      mats, "dem.particles.material", [&](std::uint32_t m) { return m < materials_.size(); },
      fmt::format("must be < {} (materials in the table)", materials_.size()));
  for (int k = 0; k < kDoubleArrays; ++k) {
    const std::string section = std::string("dem.particles.arrays.") + kArrayNames[k];
    const std::size_t b = k * n, e = (k + 1) * n;
    if (k < 15)
      check.Each(arrays, b, e, section, Finite, "must be finite");
    else
      check.Each(
          arrays, b, e, section, [](double v) { return std::isfinite(v) && v > 0; },
          "must be finite and > 0");
  }
  check.Each(xb, "dem.build_positions", Finite, "must be finite");
  const auto sc = f.Doubles("dem.scalars");
  check.That(sc.size() == kScalars, "dem.scalars",
             fmt::format("{} values: must be {}", sc.size(), std::size_t(kScalars)));
  check.That(std::isfinite(sc[kScalarTime]) && sc[kScalarTime] >= 0, "dem.scalars",
             fmt::format("time = {}: must be finite and >= 0", sc[kScalarTime]));
  check.That(std::isfinite(sc[kScalarRemovedMass]) && sc[kScalarRemovedMass] >= 0, "dem.scalars",
             fmt::format("removed mass = {}: must be finite and >= 0", sc[kScalarRemovedMass]));
  check.That(std::isfinite(sc[kScalarMaxOverlapFraction]) && sc[kScalarMaxOverlapFraction] >= 0,
             "dem.scalars",
             fmt::format("max overlap fraction = {}: must be finite and >= 0",
                         sc[kScalarMaxOverlapFraction]));
  check.That(std::isfinite(sc[kScalarSkin]) && sc[kScalarSkin] >= 0, "dem.scalars",
             fmt::format("skin = {}: must be finite and >= 0", sc[kScalarSkin]));
  const auto flags = f.U32("dem.wall_flags");
  check.That(flags.size() == walls_.size(), "dem.wall_flags",
             fmt::format("{} flags for {} walls", flags.size(), walls_.size()));
  check.Each(
      flags, "dem.wall_flags", [](std::uint32_t v) { return v <= 7; },
      "must be <= 7 (3 flag bits)");
  ContactList pairs =
      RestoreList(f, check, "dem.pairs", history_size_, n, true, ids, walls_.size());
  ContactList wall_list =
      RestoreList(f, check, "dem.walls", history_size_, n, false, ids, walls_.size());

  Particles p;
  for (auto* a : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia})
    a->resize(n);
  const auto targets = DoubleArrays(p);
  for (int k = 0; k < kDoubleArrays; ++k)
    std::copy(arrays.begin() + static_cast<std::ptrdiff_t>(k * n),
              arrays.begin() + static_cast<std::ptrdiff_t>((k + 1) * n), targets[k]);
  p.id = ids;
  p.material.assign(mats.begin(), mats.end());
  p.next_id = static_cast<std::uint32_t>(c[kCounterNextId]);
  particles_ = std::move(p);
  step_ = static_cast<std::int64_t>(c[kCounterStep]);
  stats_.rebuilds = static_cast<std::int64_t>(c[kCounterRebuilds]);
  stats_.sorts = static_cast<std::int64_t>(c[kCounterSorts]);
  stats_.removed_particles = static_cast<std::int64_t>(c[kCounterRemoved]);
  stats_.pair_contacts = c[kCounterPairContacts];
  stats_.wall_contacts = c[kCounterWallContacts];
  stats_.max_overlap_particle = static_cast<std::uint32_t>(c[kCounterMaxOverlapParticle]);
  time_ = sc[kScalarTime];
  stats_.removed_mass = sc[kScalarRemovedMass];
  stats_.max_overlap_fraction = sc[kScalarMaxOverlapFraction];
  skin_ = sc[kScalarSkin];
  xb_.assign(xb.begin(), xb.begin() + static_cast<std::ptrdiff_t>(n));
  yb_.assign(xb.begin() + static_cast<std::ptrdiff_t>(n),
             xb.begin() + static_cast<std::ptrdiff_t>(2 * n));
  zb_.assign(xb.begin() + static_cast<std::ptrdiff_t>(2 * n), xb.end());
  walls_.SetFlags(flags);
  walls_revision_ = walls_.revision();  // the saved lists already match these walls
  pairs_ = std::move(pairs);
  wall_list_ = std::move(wall_list);
  ReleaseKeys();  // checked above; rebuilt from the partners at the next build
  UpdatePartition();
  if (!options_.watchdog.failure_dump_path.empty()) {
    last_good_ = {step_, time_, particles_};
    have_snapshot_ = true;
  }
}

}  // namespace silo::dem
