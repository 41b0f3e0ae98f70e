#include "silo/hopper/discharge_measurement.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "silo/analysis/coarse_graining.hpp"
#include "silo/core/csv.hpp"

namespace silo::hopper {

namespace {

using analysis::ParticleView;

// Bins of the coarse-graining grids: one per `bin` over `extent`, at least 4, at most 4000 (the
// scene's bounds keep real hoppers far below; the cap keeps the grid's size bounded regardless).
int GridBins(double extent, double bin) {
  const double bins = extent / bin;
  return bins >= 4000.0 ? 4000 : std::max(4, static_cast<int>(bins >= 0 ? bins : 0.0));
}

analysis::OutletZone ZoneOf(const HopperScene& scene) {
  return {0.0, scene.geometry.OutletRadius(),
          scene.output.zone_height * scene.particles.MeanDiameter(),
          scene.geometry.IsSlot() ? analysis::OutletShape::kSlot : analysis::OutletShape::kDisc,
          scene.geometry.depth};
}

}  // namespace

void DischargeSeries::WriteTimeseries(const std::string& path) const {
  CsvWriter csv({"t", "v_outlet", "mass_flow", "discharged_mass", "particles_left",
                 "outlet_solid_fraction", "v_mean_axial", "particles_in_zone"});
  for (std::size_t i = 0; i < t.size(); ++i)
    csv.AddRow(
        {t[i], v_outlet[i], mass_flow[i], discharged[i], left[i], solid[i], v_mean[i], in_zone[i]});
  csv.Write(path);
}

double NextMultipleAfter(double t, double interval) {
  const double next = (std::floor(t / interval) + 1.0) * interval;
  return next > t ? next : std::nextafter(t, std::numeric_limits<double>::infinity());
}

double MeanDownwardVelocity(std::span<const double> vz) {
  if (vz.empty()) return 0.0;
  double s = 0;
  for (double v : vz) s += -v;
  return s / double(vz.size());
}

DischargeMeasurement::DischargeMeasurement(const HopperScene& scene, std::size_t particles,
                                           double interval, std::string dir)
    : scene_(scene),
      dir_(std::move(dir)),
      particles_(particles),
      interval_(interval),
      // A slot's profile spans the whole width (-b/2 to b/2): radial_bins strips per half-width.
      bins_(scene.geometry.IsSlot() ? 2 * scene.output.radial_bins : scene.output.radial_bins),
      field_times_(scene.output.field_times),
      zone_(ZoneOf(scene)),
      counter_(zone_),
      no_flow_(scene.discharge.no_flow_velocity, scene.discharge.no_flow_hold),
      pvd_(dir_ + "/particles.pvd") {
  std::sort(field_times_.begin(), field_times_.end());
}

void DischargeMeasurement::Open(const ParticleView& particles) { counter_.Update(particles); }

void DischargeMeasurement::Sample(double t, const ParticleView& particles) {
  DischargeSeries& s = series_;
  const auto sample = analysis::MeasureOutletZone(particles, zone_);
  const double crossed = counter_.Update(particles);
  const auto [sum, count] = scene_.geometry.IsSlot()
                                ? analysis::SampleSlotProfile(particles, zone_, bins_)
                                : analysis::SampleRadialProfile(particles, zone_, bins_);
  s.profile_sum.insert(s.profile_sum.end(), sum.begin(), sum.end());
  s.profile_n.insert(s.profile_n.end(), count.begin(), count.end());
  const double vm = MeanDownwardVelocity(particles.vz);
  // The paper's no-flow criterion is about a hopper that still holds its bulk: a few cohesive
  // particles left stuck on the wall of an emptied hopper are not an arch.
  const std::size_t present = particles.x.size();
  if (double(present) >= scene_.discharge.empty_fraction * double(particles_))
    no_flow_.Update(t, vm);
  s.t.push_back(t);
  s.v_outlet.push_back(sample.v_outlet);
  s.mass_flow.push_back(crossed / interval_);
  s.discharged.push_back(counter_.total_mass());
  s.left.push_back(double(present));
  s.solid.push_back(sample.solid_fraction);
  s.v_mean.push_back(vm);
  s.in_zone.push_back(double(sample.particles_in_zone));
}

std::string DischargeMeasurement::EndCondition(double t, std::size_t particles_left) const {
  const auto& d = scene_.discharge;
  if (t >= d.max_time - 0.5 * interval_) return "max_time reached";
  if (particles_left == 0) return "hopper empty";
  if (d.end == DischargeEnd::kEmpty &&
      double(particles_left) < d.empty_fraction * double(particles_))
    return "hopper empty (below empty_fraction)";
  if (no_flow_.arched() && d.end != DischargeEnd::kTime)
    return fmt::format("arched at t = {:.4g} s (no flow for {} s)", no_flow_.arched_at(),
                       d.no_flow_hold);
  if (d.end == DischargeEnd::kStationary && series_.size() > 20) {
    analysis::StationaryWindowOptions w;
    w.min_duration = d.stationary_duration;
    const auto window = analysis::DetectStationaryWindow(series_.t, series_.v_outlet, w);
    if (window.found && window.last + 3 >= series_.size()) return "stationary flow reached";
  }
  return "";
}

void DischargeMeasurement::WriteOutputsAt(
    double t, const ParticleView& particles, double wall_top, OutputSchedule& schedule,
    const std::function<std::vector<std::uint32_t>()>& contacts) {
  const double snapshot_interval = scene_.output.snapshot_interval;
  if (snapshot_interval > 0 && t >= schedule.next_snapshot - 1e-12) {
    const std::string name = fmt::format("particles_{:05d}.vtu", schedule.snapshot_index++);
    ParticleView view = particles;
    std::vector<std::uint32_t> per_particle;
    if (contacts) {
      per_particle = contacts();
      view.contacts = per_particle;
    }
    analysis::WriteParticlesVtu(dir_ + "/" + name, view);
    pvd_.Add(t, name);
    schedule.pvd_times.push_back(t);
    schedule.pvd_files += name + "\n";
    schedule.next_snapshot += snapshot_interval;
    if (!(schedule.next_snapshot >
          t - 1e-12))  // an interval below t's resolution: the next multiple
      schedule.next_snapshot = NextMultipleAfter(t, snapshot_interval);
  }
  while (schedule.next_field < field_times_.size() &&
         t >= field_times_[schedule.next_field] - 0.5 * interval_)
    WriteFields(field_times_[schedule.next_field++], particles, wall_top);
}

// r-z fields of a cone; x-z fields of a slot over its whole width, uniform over the periodic depth.
void DischargeMeasurement::WriteFields(double field_time, const ParticleView& particles,
                                       double wall_top) const {
  const double d = scene_.particles.MeanDiameter();
  const std::string path = dir_ + fmt::format("/fields_t{:.4f}.csv", field_time);
  const double width = scene_.output.field_width * d;
  const double z_max = std::max(wall_top, 4 * width);
  if (scene_.geometry.IsSlot()) {
    analysis::PlaneGrid grid;
    grid.x_max = scene_.geometry.TopRadius();
    grid.x_min = -grid.x_max;
    grid.width = width;
    grid.x_bins = GridBins(grid.x_max - grid.x_min, 0.5 * d);
    grid.z_min = 0.0;
    grid.z_max = z_max;
    grid.z_bins = GridBins(grid.z_max, 0.5 * d);
    grid.depth = scene_.geometry.depth;
    analysis::CoarseGrainPlane(particles, grid).WriteCsv(path);
    return;
  }
  analysis::AxisymmetricGrid grid;
  grid.r_max = scene_.geometry.TopRadius();
  grid.width = width;
  grid.r_bins = GridBins(grid.r_max, 0.5 * d);
  grid.z_min = 0.0;
  grid.z_max = z_max;
  grid.z_bins = GridBins(grid.z_max, 0.5 * d);
  analysis::CoarseGrain(particles, grid).WriteCsv(path);
}

std::string DischargeMeasurement::Finish(RunSummary& out) const {
  const DischargeSeries& s = series_;
  out.arched = no_flow_.arched();
  out.arched_at = no_flow_.arched_at();
  // A steady value needs a steady stretch: at least 10 samples and a fifth of the discharge
  // (bursty cohesive flows otherwise yield a window of a few samples at the very end).
  analysis::StationaryWindowOptions wopt;
  wopt.min_duration = s.t.empty() ? 0.0 : std::max(10.0 * interval_, 0.2 * s.t.back());
  const auto window = analysis::DetectStationaryWindow(s.t, s.v_outlet, wopt);
  out.stationary_found = window.found && !out.arched;
  const bool slot = scene_.geometry.IsSlot();
  CsvWriter profile = slot ? CsvWriter({"x", "x_over_half_width", "v_axial", "samples"})
                           : CsvWriter({"r", "v_axial", "samples"});
  if (out.stationary_found) {
    out.stationary_start = window.t_start;
    out.stationary_end = window.t_end;
    double mf = 0, sf = 0;
    for (std::size_t i = window.first; i <= window.last; ++i) {
      mf += s.mass_flow[i];
      sf += s.solid[i];
    }
    const double n = double(window.last - window.first + 1);
    out.v_outlet_steady = window.mean;
    out.mass_flow_steady = mf / n;
    out.outlet_porosity = 1.0 - sf / n;
    const double v76 = std::tanh(1.0) * window.mean;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s.v_outlet[i] >= v76) {
        const double v0 = i > 0 ? s.v_outlet[i - 1] : 0.0, t0 = i > 0 ? s.t[i - 1] : 0.0;
        out.t76_measured = t0 + (s.t[i] - t0) * (v76 - v0) / (s.v_outlet[i] - v0);
        break;
      }
    for (int k = 0; k < bins_; ++k) {
      double sum = 0, count = 0;
      for (std::size_t i = window.first; i <= window.last; ++i) {
        sum += s.profile_sum[i * bins_ + k];
        count += s.profile_n[i * bins_ + k];
      }
      const double mean = count > 0 ? sum / count : 0.0;
      if (slot) {
        const double x = -zone_.outlet_radius + (k + 0.5) * 2.0 * zone_.outlet_radius / bins_;
        profile.AddRow({x, x / zone_.outlet_radius, mean, count});
      } else {
        profile.AddRow({(k + 0.5) * zone_.outlet_radius / bins_, mean, count});
      }
    }
  }
  profile.Write(dir_ + (slot ? "/slot_profile.csv" : "/radial_profile.csv"));
  out.discharged_mass = counter_.total_mass();
  if (out.stationary_found) return "";
  return out.arched ? "arched" : window.reason;
}

void DischargeMeasurement::Restore(DischargeSeries series,
                                   const std::vector<std::uint32_t>& crossed,
                                   const std::vector<std::uint32_t>& above, double crossed_mass,
                                   std::optional<double> below_since, bool arched,
                                   const OutputSchedule& schedule) {
  series_ = std::move(series);
  counter_.Restore(crossed, above, crossed_mass);
  no_flow_.Restore(below_since, arched);
  std::size_t pos = 0;
  for (double t : schedule.pvd_times) {
    const std::size_t end = schedule.pvd_files.find('\n', pos);
    pvd_.Add(t, schedule.pvd_files.substr(pos, end - pos));
    pos = end + 1;
  }
}

}  // namespace silo::hopper
