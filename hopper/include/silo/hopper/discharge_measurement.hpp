// What a discharge measures, engine-independent: the outlet zone and crossing counter, the time
// series, the outlet profile, the no-flow detector, the end condition, the field and snapshot
// outputs, and the steady values of the finished run. silo's own runs (hopper_run.cpp) and the
// import of a LIGGGHTS run (liggghts_import.cpp) both measure through this one class, on
// particle arrays (analysis::ParticleView), so that the two engines' outputs are the same
// measurement of the same quantities in the same order: outputs and the end condition at the start
// of each sample interval (DischargeMeasurement::WriteOutputsAt, EndCondition), a sample at its
// end (Sample), the steady values and the profile once at the end (Finish).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "silo/analysis/flow_state.hpp"
#include "silo/analysis/outlet_meter.hpp"
#include "silo/analysis/particle_view.hpp"
#include "silo/analysis/vtk_writer.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

/// The time series of a discharge, one entry per sample (the columns of timeseries.csv), and the
/// outlet profile of every sample (samples x bins, row-major).
struct DischargeSeries {
  std::vector<double> t;            ///< since the opening [s]
  std::vector<double> v_outlet;     ///< mean downward velocity in the outlet zone [m/s]
  std::vector<double> mass_flow;    ///< mass crossed in the interval / interval [kg/s]
  std::vector<double> discharged;   ///< mass crossed since the opening [kg]
  std::vector<double> left;         ///< particles present [-]
  std::vector<double> solid;        ///< solid fraction of the outlet zone [-]
  std::vector<double> v_mean;       ///< mean downward velocity of all particles [m/s]
  std::vector<double> in_zone;      ///< particles in the outlet zone [-]
  std::vector<double> profile_sum;  ///< sum of downward velocities per bin [m/s]
  std::vector<double> profile_n;    ///< particles per bin [-]

  std::size_t size() const { return t.size(); }
  /// timeseries.csv (columns t, v_outlet, mass_flow, discharged_mass, particles_left,
  /// outlet_solid_fraction, v_mean_axial, particles_in_zone), written atomically.
  void WriteTimeseries(const std::string& path) const;
};

/// Which outputs (snapshots, fields) are written and which are due: part of a run's checkpoint.
struct OutputSchedule {
  std::uint64_t next_field = 0;      ///< index into the sorted field times
  double next_snapshot = 0;          ///< [s since the opening]
  std::uint64_t snapshot_index = 0;  ///< of the next particles_<n>.vtu
  std::vector<double> pvd_times;     ///< [s] of the snapshots written so far
  std::string pvd_files;             ///< their file names, one per line
};

/// The first multiple of `interval` after t, computed directly (a loop of += never advances when
/// the interval is below t's resolution), and always > t.
double NextMultipleAfter(double t, double interval);

/// Mean downward (-z) velocity of the particles [m/s]; 0 for none.
double MeanDownwardVelocity(std::span<const double> vz);

class DischargeMeasurement {
 public:
  /// `particles`: inserted (the no-flow and empty criteria are fractions of it); `interval`:
  /// the sample interval [s] (a whole number of steps); `dir`: the run folder.
  DischargeMeasurement(const HopperScene& scene, std::size_t particles, double interval,
                       std::string dir);

  /// At the opening: the crossing counter's reference positions.
  void Open(const analysis::ParticleView& particles);
  /// One sample at time t since the opening, at the end of an interval.
  void Sample(double t, const analysis::ParticleView& particles);
  /// Why the discharge ends at t ("" = go on): max_time, empty, arched, stationary.
  std::string EndCondition(double t, std::size_t particles_left) const;
  /// Snapshots and coarse-grained fields due at t, advancing `schedule`. `wall_top` [m] bounds the
  /// field grid; `contacts` (optional) gives each particle's number of touching contacts for the
  /// snapshot, computed only when one is due.
  void WriteOutputsAt(double t, const analysis::ParticleView& particles, double wall_top,
                      OutputSchedule& schedule,
                      const std::function<std::vector<std::uint32_t>()>& contacts = {});
  /// The steady values (window, flows, porosity, t76), arched; writes radial_profile.csv or
  /// slot_profile.csv. Returns why no stationary window was found ("" when found).
  std::string Finish(RunSummary& out) const;
  /// timeseries.csv in the run folder: the series so far (written atomically).
  void WriteTimeseries() const { series_.WriteTimeseries(dir_ + "/timeseries.csv"); }

  const DischargeSeries& series() const { return series_; }
  const analysis::OutletZone& zone() const { return zone_; }
  const analysis::OutletCrossingCounter& counter() const { return counter_; }
  const analysis::NoFlowDetector& no_flow() const { return no_flow_; }
  int profile_bins() const { return bins_; }
  double discharged_mass() const { return counter_.total_mass(); }

  /// From a checkpoint (checked by the caller): the series, the counter and the detector, and the
  /// snapshots already written, so that particles.pvd lists them again.
  void Restore(DischargeSeries series, const std::vector<std::uint32_t>& crossed,
               const std::vector<std::uint32_t>& above, double crossed_mass,
               std::optional<double> below_since, bool arched, const OutputSchedule& schedule);

 private:
  void WriteFields(double field_time, const analysis::ParticleView& particles,
                   double wall_top) const;

  const HopperScene& scene_;
  std::string dir_;
  std::size_t particles_;
  double interval_;
  int bins_;
  std::vector<double> field_times_;  // sorted
  analysis::OutletZone zone_;
  analysis::OutletCrossingCounter counter_;
  analysis::NoFlowDetector no_flow_;
  analysis::PvdSeries pvd_;
  DischargeSeries series_;
};

}  // namespace silo::hopper
