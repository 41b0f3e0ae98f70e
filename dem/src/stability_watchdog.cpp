#include "silo/dem/stability_watchdog.hpp"

#include <fmt/format.h>

#include <cmath>

#include "silo/core/atomic_file.hpp"
#include "silo/core/validation.hpp"

namespace silo::dem {

bool WatchdogOptions::IsValid(std::string* error) const {
  return Check(error, max_overlap_fraction > 0.0 && max_overlap_fraction <= 1.0,
               "watchdog.max_overlap_fraction", max_overlap_fraction, "must be in (0, 1] [-]") &&
         Check(error, speed_limit >= 0.0, "watchdog.speed_limit", speed_limit,
               "must be >= 0 [m/s] (0 = automatic)") &&
         Check(error, check_interval >= 1, "watchdog.check_interval", check_interval,
               "must be >= 1 [steps]") &&
         Check(error, snapshot_interval >= 1, "watchdog.snapshot_interval", snapshot_interval,
               "must be >= 1 [steps]");
}

void WriteSnapshotCsv(const ParticleSnapshot& s, const std::string& path) {
  std::string text = fmt::format("# step {}\n# time {:.17g} s\n", s.step, s.time);
  text += "id,material,radius,x,y,z,vx,vy,vz,wx,wy,wz\n";
  text += "-,-,m,m,m,m,m/s,m/s,m/s,rad/s,rad/s,rad/s\n";
  const Particles& p = s.particles;
  for (std::size_t i = 0; i < p.size(); ++i)
    text += fmt::format(
        "{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
        "{:.17g},{:.17g}\n",
        p.id[i], p.material[i], p.radius[i], p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i],
        p.wx[i], p.wy[i], p.wz[i]);
  WriteFileAtomically(path, text);
}

void StabilityWatchdog::Configure(const WatchdogOptions& options, double speed_limit,
                                  double time_step) {
  options_ = options;
  speed_limit_ = speed_limit;
  time_step_ = time_step;
  last_good_ = {};
  have_snapshot_ = false;
}

void StabilityWatchdog::Remember(std::int64_t step, double time, const Particles& p) {
  if (options_.failure_dump_path.empty()) return;
  last_good_.step = step;
  last_good_.time = time;
  last_good_.particles = p;
  have_snapshot_ = true;
}

void StabilityWatchdog::Fail(const Particles& p, std::size_t index, std::int64_t step, double time,
                             const std::string& what, const std::string& cause) const {
  const std::uint32_t id = index < p.size() ? p.id[index] : 0;
  std::string message = fmt::format(
      "DEM stopped at step {} (t = {:.6g} s), particle {}: {}. "
      "Likely cause: {}.",
      step, time, id, what, cause);
  if (!options_.failure_dump_path.empty() && have_snapshot_) {
    WriteSnapshotCsv(last_good_, options_.failure_dump_path);
    message += fmt::format(" Last good state (step {}) written to {}.", last_good_.step,
                           options_.failure_dump_path);
  }
  throw StabilityError(message, step, id);
}

void StabilityWatchdog::Check(const Particles& p, double skin, double max_overlap_fraction,
                              std::uint32_t max_overlap_particle, std::int64_t step,
                              double time) const {
  const double dt = time_step_;
  const double limit2 = speed_limit_ * speed_limit_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    const double sum = p.x[i] + p.y[i] + p.z[i] + v2 + p.wx[i] + p.wy[i] + p.wz[i];
    if (!std::isfinite(sum))
      Fail(p, i, step, time, "position or velocity is NaN or Inf",
           "numerical instability: the time step is too large for the stiffness, or invalid input");
    if (skin > 0.0 && v2 * dt * dt > skin * skin)
      Fail(p, i, step, time,
           fmt::format("moves {:.4g} m in one step, more than the neighbour skin {:.4g} m",
                       std::sqrt(v2) * dt, skin),
           "time step too large for the particle speed, or a particle ejected by an instability");
    if (v2 > limit2)
      Fail(p, i, step, time,
           fmt::format("speed {:.4g} m/s exceeds the limit {:.4g} m/s (energy blow-up)",
                       std::sqrt(v2), speed_limit_),
           "unstable integration (time step too large) or overlapping input releasing energy");
  }
  if (max_overlap_fraction > options_.max_overlap_fraction) {
    std::size_t index = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.id[i] == max_overlap_particle) index = i;
    Fail(p, index, step, time,
         fmt::format("overlap of {:.3g} % of the radius exceeds the allowed {:.3g} %",
                     100.0 * max_overlap_fraction, 100.0 * options_.max_overlap_fraction),
         "time step too large, or stiffness too low for the load or the cohesion (k A exceeds "
         "what the Hertz spring holds at small overlap)");
  }
}

}  // namespace silo::dem
