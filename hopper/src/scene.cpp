#include "silo/hopper/scene.hpp"

#include <cmath>
#include <numbers>

#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::hopper {

double HopperGeometry::TopRadius() const {
  return OutletRadius() + cone_height * std::tan(half_angle);
}

// Upper bound of every hopper dimension: taller and wider than any silo built (about 100 m).
constexpr double kMaxHopperSize = 1000.0;
// Particle sizes a DEM of dry bulk solids applies to: below 1 um adhesion and Brownian motion
// dominate (not modelled); above 1 m a "particle" is no longer part of a bulk solid in a hopper.
constexpr double kMinDiameter = 1e-6, kMaxDiameter = 1.0;
// Hopper dimensions in particle diameters: beyond 1e4 the hopper holds ~1e12 particles or more,
// beyond any DEM run (and its output grids would not fit in memory).
constexpr double kMaxSizeInDiameters = 1e4;

bool HopperGeometry::IsValid(std::string* error) const {
  return Check(error, outlet_diameter > 0, "hopper.outlet_diameter", outlet_diameter,
               "must be > 0 [m]") &&
         Check(error, outlet_diameter <= kMaxHopperSize, "hopper.outlet_diameter", outlet_diameter,
               "must be <= 1000 m (larger than any silo built)") &&
         Check(error, cone_height <= kMaxHopperSize, "hopper.cone_height", cone_height,
               "must be <= 1000 m (taller than any silo built)") &&
         Check(error, cylinder_height <= kMaxHopperSize, "hopper.cylinder_height", cylinder_height,
               "must be <= 1000 m (taller than any silo built)") &&
         Check(error, depth <= kMaxHopperSize, "hopper.depth", depth,
               "must be <= 1000 m (larger than any silo built)") &&
         Check(error, half_angle > 0 && half_angle < std::numbers::pi / 2, "hopper.half_angle",
               half_angle * 180 / std::numbers::pi, "must be in (0, 90) degrees") &&
         Check(error, cone_height > 0, "hopper.cone_height", cone_height, "must be > 0 [m]") &&
         Check(error, cylinder_height >= 0, "hopper.cylinder_height", cylinder_height,
               "must be >= 0 [m]") &&
         Check(error, !IsSlot() || depth > 0, "hopper.depth", depth,
               "must be > 0 for a slot [m]") &&
         Check(error, IsSlot() || depth == 0, "hopper.depth", depth, "only for shape = \"slot\"");
}

bool ParticleSpec::IsValid(std::string* error) const {
  return Check(error, diameter_min > 0, "particles.diameter_min", diameter_min,
               "must be > 0 [m]") &&
         Check(error, diameter_min >= kMinDiameter, "particles.diameter_min", diameter_min,
               "must be >= 1e-6 m (below 1 um adhesion and Brownian motion dominate: not a DEM of "
               "bulk solids)") &&
         Check(error, diameter_max <= kMaxDiameter, "particles.diameter_max", diameter_max,
               "must be <= 1 m (not a bulk solid in a hopper)") &&
         Check(error, diameter_max >= diameter_min, "particles.diameter_max", diameter_max,
               "must be >= diameter_min [m]") &&
         Check(error, !material.empty(), "particles.material", 0, "must name a material");
}

bool TimeSpec::IsValid(std::string* error) const {
  return Check(error, !step || *step > 0, "time.step", step.value_or(0), "must be > 0 [s]") &&
         Check(error, step_fraction > 0 && step_fraction <= 1, "time.step_fraction", step_fraction,
               "must be in (0, 1] (use force = true for more)") &&
         Check(
             error, step_fraction >= 1e-4, "time.step_fraction", step_fraction,
             "must be >= 1e-4 (a smaller step gains no accuracy, it only makes the run slower)") &&
         Check(error, max_expected_speed > 0, "time.max_expected_speed", max_expected_speed,
               "must be > 0 [m/s]");
}

bool FillSpec::IsValid(std::string* error) const {
  return Check(error, count > 0 || height > 0, "fill", 0, "give count > 0 or height > 0 [m]") &&
         Check(error, !(count > 0 && height > 0), "fill", 0, "give count or height, not both") &&
         Check(error, settle_kinetic_energy > 0, "fill.settle_kinetic_energy",
               settle_kinetic_energy, "must be > 0 [J]") &&
         Check(error, max_settle_time > 0, "fill.max_settle_time", max_settle_time,
               "must be > 0 [s]") &&
         Check(error, min_settle_fall_times >= 1 && min_settle_fall_times <= 10,
               "fill.min_settle_fall_times", min_settle_fall_times,
               "must be in [1, 10] (free-fall times from the insertion top)");
}

std::string ToString(DischargeEnd end) {
  switch (end) {
    case DischargeEnd::kTime:
      return "time";
    case DischargeEnd::kEmpty:
      return "empty";
    case DischargeEnd::kStationary:
      return "stationary";
    case DischargeEnd::kNoFlow:
      return "no_flow";
  }
  return "?";
}

bool DischargeSpec::IsValid(std::string* error) const {
  return Check(error, max_time > 0, "discharge.max_time", max_time, "must be > 0 [s]") &&
         Check(error, empty_fraction > 0 && empty_fraction < 1, "discharge.empty_fraction",
               empty_fraction, "must be in (0, 1)") &&
         Check(error, stationary_duration > 0, "discharge.stationary_duration", stationary_duration,
               "must be > 0 [s]") &&
         Check(error, no_flow_velocity > 0, "discharge.no_flow_velocity", no_flow_velocity,
               "must be > 0 [m/s]") &&
         Check(error, no_flow_hold > 0, "discharge.no_flow_hold", no_flow_hold, "must be > 0 [s]");
}

bool OutputSpec::IsValid(std::string* error) const {
  bool ok =
      Check(error, timeseries_interval > 0, "output.timeseries_interval", timeseries_interval,
            "must be > 0 [s]") &&
      Check(error, snapshot_interval >= 0, "output.snapshot_interval", snapshot_interval,
            "must be >= 0 [s] (0: none)") &&
      Check(error, checkpoint_interval >= 0, "output.checkpoint_interval", checkpoint_interval,
            "must be >= 0 [s] (0: none)") &&
      Check(error, checkpoint_interval == 0 || checkpoint_interval >= 1e-6,
            "output.checkpoint_interval", checkpoint_interval,
            "must be 0 (none) or >= 1e-6 s (more often, the run would do little but write "
            "checkpoints)") &&
      Check(error, snapshot_interval == 0 || snapshot_interval >= timeseries_interval,
            "output.snapshot_interval", snapshot_interval,
            "must be 0 (none) or >= timeseries_interval (snapshots are taken at samples) [s]") &&
      Check(error, radial_bins >= 1 && radial_bins <= 10000, "output.radial_bins", radial_bins,
            "must be in [1, 10000]") &&
      Check(error, zone_height > 0 && zone_height <= 1000, "output.zone_height", zone_height,
            "must be in (0, 1000] [particle diameters]") &&
      Check(error, field_width > 0 && field_width <= 1000, "output.field_width", field_width,
            "must be in (0, 1000] [particle diameters]") &&
      Check(error, field_times.size() <= 1000, "output.field_times", field_times.size(),
            "at most 1000 times (each writes a file)");
  for (double t : field_times)
    ok = ok && Check(error, t >= 0, "output.field_times", t, "must be >= 0 [s]");
  return ok;
}

std::size_t HopperScene::MaterialIndex(const std::string& material_name) const {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == material_name) return i;
  throw InvalidParameters("material '" + material_name + "' is not defined in [[material]]");
}

bool HopperScene::IsValid(std::string* error) const {
  if (!(geometry.IsValid(error) && particles.IsValid(error) && time.IsValid(error) &&
        fill.IsValid(error) && discharge.IsValid(error) && output.IsValid(error) &&
        particle_particle.IsValid(error) && particle_wall.IsValid(error) && fluid.IsValid(error)))
    return false;
  for (const auto& m : materials)
    if (!m.IsValid(error)) return false;
  bool have_particle = false, have_wall = false;
  for (const auto& m : materials) {
    have_particle = have_particle || m.name == particles.material;
    have_wall = have_wall || m.name == wall_material;
  }
  return Check(error, have_particle, "particles.material", 0, "names no [[material]]") &&
         Check(error, have_wall, "hopper.wall_material", 0, "names no [[material]]") &&
         Check(error, geometry.outlet_diameter > 2.0 * particles.diameter_max,
               "hopper.outlet_diameter", geometry.outlet_diameter,
               "must exceed two particle diameters") &&
         Check(error, 2.0 * geometry.TopRadius() <= kMaxSizeInDiameters * particles.diameter_min,
               "hopper.cone_height", geometry.cone_height,
               "makes the hopper top wider than 1e4 particle diameters (~1e12 particles: beyond "
               "any DEM run)") &&
         Check(error,
               geometry.cone_height + geometry.cylinder_height <=
                   kMaxSizeInDiameters * particles.diameter_min,
               "hopper.cylinder_height", geometry.cylinder_height,
               "makes the hopper taller than 1e4 particle diameters (~1e12 particles: beyond any "
               "DEM run)") &&
         Check(error, output.timeseries_interval <= discharge.max_time,
               "output.timeseries_interval", output.timeseries_interval,
               "must be <= discharge.max_time (else there is no sample) [s]") &&
         Check(
             error,
             !geometry.IsSlot() || geometry.depth >= kMinDepthInDiameters * particles.diameter_max,
             "hopper.depth", geometry.depth,
             "must be >= 3.75 x the largest particle diameter (periodic box rule: 3 cells of "
             "diameter + "
             "skin, skin = 0.25 diameter) [m]");
}

HopperScene PaperScene() {
  HopperScene s;
  s.name = "paper";
  s.description = "Table 1 of the paper as printed (E = 3000 GPa, G = 1064 GPa), k = 0.2e6 J/m^3";
  dem::Material particle;
  particle.name = "particle";
  particle.youngs_modulus = 3000e9;
  particle.poisson_ratio = 3000.0 / (2.0 * 1064.0) - 1.0;
  particle.density = 1190.0;
  dem::Material wall = particle;
  wall.name = "wall";
  s.materials = {particle, wall};
  s.particle_particle.restitution = s.particle_wall.restitution = 0.85;
  s.particle_particle.friction = s.particle_wall.friction = 0.5;
  s.particle_particle.cohesion_energy_density = s.particle_wall.cohesion_energy_density = 0.2e6;
  s.time.step = 2e-10;
  s.fill.height = 0.04;
  return s;
}

}  // namespace silo::hopper
