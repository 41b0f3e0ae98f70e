// Cheap per-step checks for the failures that ruin DEM runs, and what to do when one fires.
// Simulation::Step() runs them each `check_interval` steps; the first failed rule throws a
// StabilityError naming the step, the particle (persistent id) and the likely cause:
//  - an overlap beyond max_overlap_fraction of the smaller radius (step too large, stiffness too
//    low for the cohesion or the load),
//  - a displacement in one step beyond the neighbour skin (step too large, particle ejected),
//  - NaN or Inf in a position or velocity,
//  - a particle faster than speed_limit: kinetic-energy blow-up (instability).
// Every `snapshot_interval` steps that pass, the state is copied; on failure it is written
// atomically as CSV to failure_dump_path (if set), so the last good state is left on disk.
// StabilityWatchdog is this service for one run: the time loop scans the per-particle rules in
// the pass of its half kick (AnyUnstable, cheap and thread-parallel) and calls Check() (serial,
// finds the first failing particle in index order and writes the message) only when a scan
// failed or the largest overlap is beyond the limit, so the message is the one a full check gives.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "silo/core/error.hpp"
#include "silo/dem/particles.hpp"

namespace silo::dem {

struct WatchdogOptions {
  bool enabled = true;
  double max_overlap_fraction = 0.1;  ///< overlap / min(R_i, R_j) allowed [-] (in (0, 1])
  double speed_limit = 0.0;           ///< [m/s]; 0 = 50 x the simulation's max_expected_speed
  int check_interval = 1;             ///< steps between checks (>= 1)
  int snapshot_interval = 1000;       ///< steps between in-memory good states (>= 1)
  std::string failure_dump_path;      ///< CSV of the last good state on failure; "" = none
  bool IsValid(std::string* error) const;
};

class StabilityError : public NumericalError {
 public:
  StabilityError(std::string message, std::int64_t step, std::uint32_t particle_id)
      : NumericalError(std::move(message)), step_(step), particle_id_(particle_id) {}
  std::int64_t step() const { return step_; }
  std::uint32_t particle_id() const { return particle_id_; }

 private:
  std::int64_t step_;
  std::uint32_t particle_id_;
};

/// A copy of the particle state at one step.
struct ParticleSnapshot {
  std::int64_t step = 0;
  double time = 0.0;  ///< [s]
  Particles particles;
};

/// Writes the snapshot as CSV (columns id, material, radius, x, y, z, vx, vy, vz, wx, wy, wz in
/// SI units, with `# step`/`# time` comment lines), atomically.
void WriteSnapshotCsv(const ParticleSnapshot& snapshot, const std::string& path);

class StabilityWatchdog {
 public:
  /// speed_limit: the resolved limit [m/s] (> 0); time_step: dt [s].
  void Configure(const WatchdogOptions& options, double speed_limit, double time_step);
  const WatchdogOptions& options() const { return options_; }
  double speed_limit() const { return speed_limit_; }  ///< [m/s]
  /// Whether the step that ends with step number `step` is checked.
  bool CheckDue(std::int64_t step) const {
    return options_.enabled && step % options_.check_interval == 0;
  }
  /// True if a particle in [begin, end) breaks a per-particle rule of Check() (the same
  /// expressions); skin: the lists' skin [m] (0 = no displacement rule).
  bool AnyUnstable(const Particles& p, std::size_t begin, std::size_t end, double skin) const {
    const double dt = time_step_;
    const double limit2 = speed_limit_ * speed_limit_;
    for (std::size_t i = begin; i < end; ++i) {
      const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
      const double sum = p.x[i] + p.y[i] + p.z[i] + v2 + p.wx[i] + p.wy[i] + p.wz[i];
      if (!std::isfinite(sum) || (skin > 0.0 && v2 * dt * dt > skin * skin) || v2 > limit2)
        return true;
    }
    return false;
  }
  /// Throws StabilityError for the first particle in index order that breaks a per-particle
  /// rule, else if max_overlap_fraction [-] (of particle id max_overlap_particle) is beyond the
  /// limit. step, time [s]: the state's, for the message.
  void Check(const Particles& p, double skin, double max_overlap_fraction,
             std::uint32_t max_overlap_particle, std::int64_t step, double time) const;
  /// Throws StabilityError for particle `index` of p: what broke and the likely cause, and the
  /// last good state written to failure_dump_path if there is one.
  [[noreturn]] void Fail(const Particles& p, std::size_t index, std::int64_t step, double time,
                         const std::string& what, const std::string& cause) const;
  /// Whether the state after step number `step` is kept as the last good one.
  bool SnapshotDue(std::int64_t step) const {
    return !options_.failure_dump_path.empty() && step % options_.snapshot_interval == 0;
  }
  /// Keeps a copy of p as the last good state (only when failure_dump_path is set).
  void Remember(std::int64_t step, double time, const Particles& p);
  /// Bytes held by the last good state.
  std::size_t MemoryBytes() const {
    return options_.failure_dump_path.empty() ? 0 : last_good_.particles.MemoryBytes();
  }

 private:
  WatchdogOptions options_;
  double speed_limit_ = 0.0;
  double time_step_ = 0.0;
  ParticleSnapshot last_good_;
  bool have_snapshot_ = false;
};

}  // namespace silo::dem
