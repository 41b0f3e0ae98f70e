#include "silo/analysis/outlet_meter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::analysis {

bool OutletZone::IsValid(std::string* error) const {
  return Check(error, std::isfinite(outlet_z), "outlet_z", outlet_z, "must be finite [m]") &&
         Check(error, outlet_radius > 0, "outlet_radius", outlet_radius, "must be > 0 [m]") &&
         Check(error, height > 0, "height", height, "must be > 0 [m]") &&
         Check(error, shape != OutletShape::kSlot || depth > 0, "depth", depth,
               "must be > 0 for a slot outlet [m]");
}

double OutletZone::Volume() const {
  return shape == OutletShape::kSlot ? 2.0 * outlet_radius * height * depth
                                     : std::numbers::pi * (outlet_radius * outlet_radius) * height;
}

double SphereVolumeBetweenPlanes(double zc, double radius, double z0, double z1) {
  // Volume of the part of the sphere below height s (relative to its bottom): pi s^2 (3R - s)/3.
  auto below = [&](double z) {
    const double s = std::clamp(z - (zc - radius), 0.0, 2.0 * radius);
    return std::numbers::pi * s * s * (3.0 * radius - s) / 3.0;
  };
  return std::max(0.0, below(z1) - below(z0));
}

OutletSample MeasureOutletZone(const ParticleView& p, const OutletZone& zone) {
  RequireValid(zone);
  p.Validate();
  const double z0 = zone.outlet_z, z1 = zone.outlet_z + zone.height;
  OutletSample s;
  double v_sum = 0.0, volume = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!zone.Over(p.x[i], p.y[i])) continue;
    volume += SphereVolumeBetweenPlanes(p.z[i], p.radius[i], z0, z1);
    if (p.z[i] >= z0 && p.z[i] < z1) {
      v_sum += -p.vz[i];
      ++s.particles_in_zone;
    }
  }
  s.v_outlet = s.particles_in_zone > 0 ? v_sum / double(s.particles_in_zone) : 0.0;
  s.solid_fraction = volume / zone.Volume();
  return s;
}

double OutletCrossingCounter::Update(const ParticleView& p) {
  p.Validate();
  double crossed_mass = 0.0;
  std::unordered_set<std::uint32_t> above;
  above.reserve(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::uint32_t id = p.id[i];
    if (p.z[i] >= zone_.outlet_z) {
      above.insert(id);
      continue;
    }
    const bool was_above = above_.count(id) > 0;
    const bool inside = zone_.Over(p.x[i], p.y[i]);
    if (was_above && inside && crossed_.insert(id).second) crossed_mass += p.mass[i];
  }
  above_ = std::move(above);
  total_mass_ += crossed_mass;
  return crossed_mass;
}

void OutletCrossingCounter::Restore(const std::vector<std::uint32_t>& crossed_ids,
                                    const std::vector<std::uint32_t>& above_ids,
                                    double total_mass) {
  crossed_ = std::unordered_set<std::uint32_t>(crossed_ids.begin(), crossed_ids.end());
  above_ = std::unordered_set<std::uint32_t>(above_ids.begin(), above_ids.end());
  total_mass_ = total_mass;
}

std::vector<std::uint32_t> OutletCrossingCounter::AboveIds() const {
  std::vector<std::uint32_t> ids(above_.begin(), above_.end());
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<std::uint32_t> OutletCrossingCounter::CrossedIds() const {
  std::vector<std::uint32_t> ids(crossed_.begin(), crossed_.end());
  std::sort(ids.begin(), ids.end());
  return ids;
}

RadialProfile::RadialProfile(OutletZone zone, int bins) : zone_(zone) {
  RequireValid(zone_);
  if (bins < 1) throw Error("RadialProfile: bins = " + std::to_string(bins) + " must be >= 1");
  sum_.assign(bins, 0.0);
  count_.assign(bins, 0);
}

RadialSample SampleRadialProfile(const ParticleView& p, const OutletZone& zone, int bins) {
  p.Validate();
  RadialSample s{std::vector<double>(bins, 0.0), std::vector<double>(bins, 0.0)};
  const double z0 = zone.outlet_z, z1 = zone.outlet_z + zone.height;
  const double width = zone.outlet_radius / bins;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.z[i] < z0 || p.z[i] >= z1) continue;
    const double r = std::hypot(p.x[i], p.y[i]);
    if (r > zone.outlet_radius) continue;
    const int k = std::min(bins - 1, static_cast<int>(r / width));
    s.sum[k] += -p.vz[i];
    s.count[k] += 1.0;
  }
  return s;
}

RadialSample SampleSlotProfile(const ParticleView& p, const OutletZone& zone, int bins) {
  p.Validate();
  RadialSample s{std::vector<double>(bins, 0.0), std::vector<double>(bins, 0.0)};
  const double z0 = zone.outlet_z, z1 = zone.outlet_z + zone.height;
  const double width = 2.0 * zone.outlet_radius / bins;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.z[i] < z0 || p.z[i] >= z1 || std::abs(p.x[i]) > zone.outlet_radius) continue;
    const int k = std::clamp(static_cast<int>((p.x[i] + zone.outlet_radius) / width), 0, bins - 1);
    s.sum[k] += -p.vz[i];
    s.count[k] += 1.0;
  }
  return s;
}

void RadialProfile::Add(const ParticleView& p) {
  const RadialSample s = SampleRadialProfile(p, zone_, bins());
  for (int k = 0; k < bins(); ++k) {
    sum_[k] += s.sum[k];
    count_[k] += static_cast<std::size_t>(s.count[k]);
  }
}

double RadialProfile::BinCentre(int k) const { return (k + 0.5) * zone_.outlet_radius / bins(); }

double RadialProfile::MeanVelocity(int k) const {
  return count_[k] > 0 ? sum_[k] / double(count_[k]) : 0.0;
}

}  // namespace silo::analysis
