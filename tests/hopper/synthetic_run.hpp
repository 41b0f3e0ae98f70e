// Run folders written by hand (summary.json and timeseries.csv), for testing what reads finished
// runs (the verdict replay, the replicate reduction) against outcomes known by construction,
// without the DEM.
#pragma once

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "silo/core/csv.hpp"
#include "silo/hopper/run_record.hpp"

namespace silo::hopper::testing {

/// What a synthetic run does after the opening (sampled every `interval` seconds).
struct SyntheticRun {
  double particles = 1000;    ///< the fill [-]
  double grain_mass = 1e-6;   ///< [kg]
  double interval = 1e-3;     ///< [s]
  double flow_rate = 2e4;     ///< grains per second while it flows [1/s]
  double arch_at = -1;        ///< [s] the flow stops for good here (< 0: never)
  double trickle_after = -1;  ///< [s] from here on it only trickles (flow_rate / 100; < 0: never)
  double max_time = 0.4;      ///< [s] the run's max_time (its cap)
  double hold = 0.0495;       ///< [s] the run's no-flow hold (off the 1 ms sample grid)
  double v_flow = 0.05;       ///< [m/s] mean axial velocity while flowing
  double v_trickle = 2e-3;    ///< [m/s] while trickling (above the 1 mm/s criterion)
};

/// Writes `dir` as the run would have: it stops at its first end (max_time, half the fill out,
/// or no flow for `hold`), with summary.json's arched and end_reason to match.
inline void WriteSyntheticRun(const std::string& dir, const SyntheticRun& r) {
  std::filesystem::create_directories(dir);
  CsvWriter csv({"t", "v_outlet", "mass_flow", "discharged_mass", "particles_left",
                 "outlet_solid_fraction", "v_mean_axial", "particles_in_zone"});
  double out = 0;
  std::optional<double> below_since;
  std::string end;
  bool arched = false;
  for (int i = 1; end.empty(); ++i) {
    const double t = i * r.interval;
    double rate = r.flow_rate, v = r.v_flow;
    if (r.arch_at >= 0 && t > r.arch_at)
      rate = 0, v = 0;
    else if (r.trickle_after >= 0 && t > r.trickle_after)
      rate = r.flow_rate / 100, v = r.v_trickle;
    out = std::min(r.particles, out + rate * r.interval);
    const double left = r.particles - out;
    csv.AddRow({t, v, rate * r.grain_mass, out * r.grain_mass, left, 0.5, v, 10});
    if (left >= 0.5 * r.particles) {
      if (std::abs(v) < 1e-3) {
        if (!below_since) below_since = t;
        arched = arched || t - *below_since >= r.hold;
      } else {
        below_since.reset();
      }
    }
    if (t >= r.max_time - 0.5 * r.interval)
      end = "max_time reached";
    else if (left < 0.5 * r.particles)
      end = "hopper empty (below empty_fraction)";
    else if (arched)
      end = "arched at t = ... s";
  }
  csv.Write(dir + "/timeseries.csv");
  RunRecord rec;
  rec.scene = "synthetic";
  rec.completed = true;
  rec.end_reason = end;
  rec.arched = arched;  // the detector's state, as the run records it (also at max_time)
  rec.particles = std::uint64_t(r.particles);
  rec.initial_mass = r.particles * r.grain_mass;
  rec.discharged_mass = out * r.grain_mass;
  rec.particle_steps = 1e6;
  WriteRunRecord(rec, dir + "/summary.json");
}

}  // namespace silo::hopper::testing
