#include "silo/hopper/scene_io.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "silo/core/error.hpp"
#include "silo/core/units.hpp"
#include "silo/core/validation.hpp"

namespace silo::hopper {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Validates `value` with IsValid and, on failure, points at the key that the message names.
template <class T>
void RequireValidAt(const T& value, const InputTable& table) {
  std::string message;
  if (value.IsValid(&message)) return;
  auto [field, rule] = SplitValidationMessage(message);
  if (const auto dot = field.rfind('.'); dot != std::string::npos) field = field.substr(dot + 1);
  if (table.Has(field)) table.Fail(field, rule);
  // A slot's width read from outlet_width: point at it.
  if (field == "outlet_diameter" && table.Has("outlet_width")) table.Fail("outlet_width", rule);
  // diameter_min/max given as one `diameter`: point at it.
  if (field.starts_with("diameter_") && table.Has("diameter")) table.Fail("diameter", rule);
  throw InputError(table.Where(), table.path().empty() ? field : table.path() + "." + field, "",
                   rule + " (value from the defaults)");
}

dem::PairProperties ReadPair(const InputTable& t, dem::PairProperties p) {
  p.restitution = t.GetDouble("restitution", p.restitution);
  p.friction = t.GetDouble("friction", p.friction);
  p.rolling_friction = t.GetDouble("rolling_friction", p.rolling_friction);
  p.cohesion_energy_density = ReadQuantity(t, "cohesion_energy_density", Dimension::kEnergyDensity,
                                           p.cohesion_energy_density);
  RequireValidAt(p, t);
  return p;
}

}  // namespace

HopperScene ReadScene(const std::string& path) {
  HopperScene s = ReadScene(InputTable::ParseFile(path));
  s.source = path;
  return s;
}

// One reader per section of the scene file; each reads its keys into `s` and checks its own rules
// at the key's line (RequireValidAt). ReadScene then rejects unknown keys and checks the rules that
// span sections.
namespace {

void ReadHopperSection(const InputTable& t, HopperScene& s) {
  const InputTable hopper = t.RequireTable("hopper");
  HopperGeometry& g = s.geometry;
  const std::string shape = hopper.GetChoice("shape", {"cone", "slot"}, "cone");
  g.shape = shape == "slot" ? HopperShapeKind::kSlot : HopperShapeKind::kCone;
  if (g.IsSlot()) {
    // The slot width b: `outlet_width` is the clearer name, `outlet_diameter` is accepted too.
    const auto width = ReadOptionalQuantity(hopper, "outlet_width", Dimension::kLength);
    if (width && hopper.Has("outlet_diameter"))
      hopper.Fail("outlet_width",
                  "give outlet_width or outlet_diameter (both are the slot width b), not both");
    g.outlet_diameter =
        width ? *width
              : ReadQuantity(hopper, "outlet_diameter", Dimension::kLength, g.outlet_diameter);
    const auto depth = ReadOptionalQuantity(hopper, "depth", Dimension::kLength);
    if (!depth)
      hopper.Fail("depth",
                  "required for shape = \"slot\": the periodic extent of the slot along y [m]");
    g.depth = *depth;
    if (hopper.Has("top_diameter"))
      hopper.Fail("top_diameter", "not for shape = \"slot\": give cone_height");
  } else {
    for (const char* key : {"outlet_width", "depth"})
      if (hopper.Has(key)) hopper.Fail(key, "only for shape = \"slot\"");
    g.outlet_diameter =
        ReadQuantity(hopper, "outlet_diameter", Dimension::kLength, g.outlet_diameter);
  }
  g.half_angle = ReadQuantity(hopper, "half_angle", Dimension::kAngle, g.half_angle / kDeg) * kDeg;
  const auto cone_height = ReadOptionalQuantity(hopper, "cone_height", Dimension::kLength);
  const auto top_diameter = ReadOptionalQuantity(hopper, "top_diameter", Dimension::kLength);
  if (cone_height && top_diameter)
    hopper.Fail("top_diameter", "give cone_height or top_diameter, not both");
  if (cone_height) g.cone_height = *cone_height;
  g.cylinder_height =
      ReadQuantity(hopper, "cylinder_height", Dimension::kLength, g.cylinder_height);
  s.wall_material = hopper.GetString("wall_material", s.wall_material);
  RequireValidAt(g, hopper);
  if (top_diameter) {
    if (!(*top_diameter > g.outlet_diameter))
      hopper.Fail("top_diameter",
                  fmt::format("must exceed outlet_diameter = {} m (the outlet cannot "
                              "be wider than the cone top)",
                              g.outlet_diameter));
    g.cone_height = 0.5 * (*top_diameter - g.outlet_diameter) / std::tan(g.half_angle);
  }
}

void ReadParticlesSection(const InputTable& t, HopperScene& s) {
  const HopperGeometry& g = s.geometry;
  const InputTable hopper = t.RequireTable("hopper");
  const InputTable particles = t.RequireTable("particles");
  ParticleSpec& p = s.particles;
  if (const auto d = ReadOptionalQuantity(particles, "diameter", Dimension::kLength)) {
    if (particles.Has("diameter_min") || particles.Has("diameter_max"))
      particles.Fail("diameter", "give diameter or diameter_min/diameter_max, not both");
    p.diameter_min = p.diameter_max = *d;
  } else {
    p.diameter_min = ReadQuantity(particles, "diameter_min", Dimension::kLength, p.diameter_min);
    p.diameter_max = ReadQuantity(particles, "diameter_max", Dimension::kLength, p.diameter_max);
  }
  p.material = particles.GetString("material", p.material);
  RequireValidAt(p, particles);
  if (g.IsSlot() && !(g.depth >= kMinDepthInDiameters * p.diameter_max))
    hopper.Fail(
        "depth",
        fmt::format("{} m is too small for particles of diameter {} m: must be >= {} x the largest "
                    "diameter = {} m (periodic box rule: three neighbour-list cells of diameter + "
                    "skin, skin = 0.25 diameter)",
                    g.depth, p.diameter_max, kMinDepthInDiameters,
                    kMinDepthInDiameters * p.diameter_max));
}

void ReadMaterials(const InputTable& t, HopperScene& s) {
  for (const InputTable& m : t.TableArray("material")) {
    dem::Material mat;
    mat.name = m.RequireString("name");
    mat.youngs_modulus =
        ReadQuantity(m, "youngs_modulus", Dimension::kPressure, mat.youngs_modulus);
    if (const auto G = ReadOptionalQuantity(m, "shear_modulus", Dimension::kPressure)) {
      if (m.Has("poisson_ratio"))
        m.Fail("shear_modulus", "give poisson_ratio or shear_modulus, not both");
      mat.poisson_ratio = mat.youngs_modulus / (2.0 * *G) - 1.0;  // isotropic: G = E / (2 (1 + nu))
      if (!(mat.poisson_ratio >= 0 && mat.poisson_ratio < 0.5))
        m.Fail("shear_modulus",
               fmt::format("implies Poisson's ratio E/2G - 1 = {:.4g}, outside [0, 0.5)",
                           mat.poisson_ratio));
    } else {
      mat.poisson_ratio = m.GetDouble("poisson_ratio", mat.poisson_ratio);
    }
    mat.density = ReadQuantity(m, "density", Dimension::kDensity, mat.density);
    RequireValidAt(mat, m);
    for (const auto& other : s.materials)
      if (other.name == mat.name) m.Fail("name", "material defined twice");
    s.materials.push_back(mat);
  }
  if (s.materials.empty())
    throw InputError(t.Where(), "material", "", "at least one [[material]] is required");
}

void ReadContactSection(const InputTable& t, HopperScene& s) {
  if (const auto contact = t.OptionalTable("contact")) {
    s.particle_particle = ReadPair(*contact, s.particle_particle);
    s.particle_wall = s.particle_particle;
    // With wall_material = the particle material, the walls get a copy of it (hopper_builder.cpp),
    // so these particle-wall values apply all the same.
    if (const auto wall = contact->OptionalTable("wall"))
      s.particle_wall = ReadPair(*wall, s.particle_wall);
    const std::string cohesion =
        contact->GetChoice("cohesion_model", {"none", "sjkr", "sjkr2"}, "sjkr");
    s.cohesion_model = cohesion == "none"   ? dem::CohesionChoice::kNone
                       : cohesion == "sjkr" ? dem::CohesionChoice::kSjkr
                                            : dem::CohesionChoice::kSjkr2;
    const std::string rolling =
        contact->GetChoice("rolling", {"none", "constant_torque", "elastic_plastic"}, "none");
    s.rolling = rolling == "none"              ? dem::RollingChoice::kNone
                : rolling == "constant_torque" ? dem::RollingChoice::kConstantTorque
                                               : dem::RollingChoice::kElasticPlastic;
  }
}

void ReadFluidSection(const InputTable& t, HopperScene& s) {
  if (const auto fluid = t.OptionalTable("fluid")) {
    const std::string model = fluid->GetChoice("model", {"air", "none", "custom"}, "air");
    s.drag = model != "none";
    if (model == "custom") {
      s.fluid.density = ReadQuantity(*fluid, "density", Dimension::kDensity, s.fluid.density);
      s.fluid.viscosity =
          ReadQuantity(*fluid, "viscosity", Dimension::kViscosity, s.fluid.viscosity);
    } else if (fluid->Has("density") || fluid->Has("viscosity")) {
      fluid->Fail(fluid->Has("density") ? "density" : "viscosity", "only with model = \"custom\"");
    }
    RequireValidAt(s.fluid, *fluid);
  }
}

void ReadTimeSection(const InputTable& t, HopperScene& s) {
  if (const auto time = t.OptionalTable("time")) {
    s.time.step = ReadOptionalQuantity(*time, "step", Dimension::kTime);
    if (s.time.step && time->Has("step_fraction"))
      time->Fail("step_fraction", "give step or step_fraction, not both");
    s.time.step_fraction = time->GetDouble("step_fraction", s.time.step_fraction);
    s.time.force = time->GetBool("force", s.time.force);
    s.time.max_expected_speed =
        ReadQuantity(*time, "max_expected_speed", Dimension::kVelocity, s.time.max_expected_speed);
    RequireValidAt(s.time, *time);
  }
}

void ReadFillSection(const InputTable& t, HopperScene& s) {
  const HopperGeometry& g = s.geometry;
  const InputTable fill = t.RequireTable("fill");
  if (const auto count = fill.OptionalInt("count", 1, 1'000'000'000))
    s.fill.count = static_cast<std::size_t>(*count);
  s.fill.height = ReadQuantity(fill, "height", Dimension::kLength, 0.0);
  const std::int64_t seed = fill.GetInt("seed", 1, 0, std::numeric_limits<std::int64_t>::max());
  s.fill.seed = static_cast<std::uint64_t>(seed);
  s.fill.settle_kinetic_energy =
      ReadQuantity(fill, "settle_kinetic_energy", Dimension::kEnergy, s.fill.settle_kinetic_energy);
  s.fill.max_settle_time =
      ReadQuantity(fill, "max_settle_time", Dimension::kTime, s.fill.max_settle_time);
  s.fill.settle_with_cohesion = fill.GetBool("settle_with_cohesion", s.fill.settle_with_cohesion);
  s.fill.min_settle_fall_times =
      fill.GetDouble("min_settle_fall_times", s.fill.min_settle_fall_times);
  RequireValidAt(s.fill, fill);
  if (s.fill.height > g.cone_height + g.cylinder_height)
    fill.Fail("height",
              fmt::format("exceeds the hopper height {} m", g.cone_height + g.cylinder_height));
}

void ReadDischargeSection(const InputTable& t, HopperScene& s) {
  if (const auto d = t.OptionalTable("discharge")) {
    const std::string end = d->GetChoice("end", {"time", "empty", "stationary", "no_flow"}, "time");
    s.discharge.end = end == "time"         ? DischargeEnd::kTime
                      : end == "empty"      ? DischargeEnd::kEmpty
                      : end == "stationary" ? DischargeEnd::kStationary
                                            : DischargeEnd::kNoFlow;
    s.discharge.max_time = ReadQuantity(*d, "max_time", Dimension::kTime, s.discharge.max_time);
    s.discharge.empty_fraction = d->GetDouble("empty_fraction", s.discharge.empty_fraction);
    s.discharge.stationary_duration =
        ReadQuantity(*d, "stationary_duration", Dimension::kTime, s.discharge.stationary_duration);
    s.discharge.no_flow_velocity =
        ReadQuantity(*d, "no_flow_velocity", Dimension::kVelocity, s.discharge.no_flow_velocity);
    s.discharge.no_flow_hold =
        ReadQuantity(*d, "no_flow_hold", Dimension::kTime, s.discharge.no_flow_hold);
    RequireValidAt(s.discharge, *d);
  }
}

void ReadOutputSection(const InputTable& t, HopperScene& s) {
  if (const auto o = t.OptionalTable("output")) {
    OutputSpec& out = s.output;
    out.timeseries_interval =
        ReadQuantity(*o, "timeseries_interval", Dimension::kTime, out.timeseries_interval);
    out.snapshot_interval =
        ReadQuantity(*o, "snapshot_interval", Dimension::kTime, out.snapshot_interval);
    out.field_times = o->GetDoubleArray("field_times");
    out.checkpoint_interval =
        ReadQuantity(*o, "checkpoint_interval", Dimension::kTime, out.checkpoint_interval);
    out.radial_bins = static_cast<int>(o->GetInt("radial_bins", out.radial_bins, 1, 10000));
    out.zone_height = o->GetDouble("zone_height", out.zone_height);
    out.field_width = o->GetDouble("field_width", out.field_width);
    RequireValidAt(out, *o);
  }
}

// A rule across sections ("hopper.cylinder_height ..."): at the key's line where it was given.
void CheckAcrossSections(const InputTable& t, const HopperScene& s) {
  std::string message;
  if (!s.IsValid(&message)) {
    const auto [field, rule] = SplitValidationMessage(message);
    if (const auto dot = field.find('.'); dot != std::string::npos && t.Has(field.substr(0, dot))) {
      const InputTable section = t.RequireTable(field.substr(0, dot));
      const std::string key = field.substr(dot + 1);
      if (section.Has(key)) section.Fail(key, rule);
      if (key == "outlet_diameter" && section.Has("outlet_width"))
        section.Fail("outlet_width", rule);
    }
    throw InputError(InputLocation{t.file(), 0}, field, "", rule);
  }
}

}  // namespace

HopperScene ReadScene(const InputTable& t) {
  HopperScene s;
  s.source = t.file();
  s.name = t.GetString("name", s.name);
  s.description = t.GetString("description", "");
  ReadHopperSection(t, s);
  ReadParticlesSection(t, s);
  ReadMaterials(t, s);
  ReadContactSection(t, s);
  ReadFluidSection(t, s);
  ReadTimeSection(t, s);
  ReadFillSection(t, s);
  ReadDischargeSection(t, s);
  ReadOutputSection(t, s);
  t.RejectUnknownKeys();
  CheckAcrossSections(t, s);
  return s;
}

std::string DescribeScene(const HopperScene& s) {
  std::string out;
  out += fmt::format("name = \"{}\"\n", s.name);
  const auto& g = s.geometry;
  out += fmt::format(
      "[hopper]\noutlet_diameter = {:.17g}\nhalf_angle = {:.17g}\ncone_height = {:.17g}\n"
      "cylinder_height = {:.17g}\nwall_material = \"{}\"\n",
      g.outlet_diameter, g.half_angle / kDeg, g.cone_height, g.cylinder_height, s.wall_material);
  // Only a slot adds lines, so a cone scene's description (and the cache keys hashed from it)
  // is unchanged.
  if (g.IsSlot())
    out += fmt::format("shape = \"slot\"\nslot_width = {:.17g}\ndepth = {:.17g}\n",
                       g.outlet_diameter, g.depth);
  out += fmt::format(
      "[particles]\ndiameter_min = {:.17g}\ndiameter_max = {:.17g}\nmaterial = \"{}\"\n",
      s.particles.diameter_min, s.particles.diameter_max, s.particles.material);
  for (const auto& m : s.materials)
    out += fmt::format(
        "[[material]]\nname = \"{}\"\nyoungs_modulus = {:.17g}\npoisson_ratio = {:.17g}\n"
        "density = {:.17g}\n",
        m.name, m.youngs_modulus, m.poisson_ratio, m.density);
  auto pair = [](const dem::PairProperties& p) {
    return fmt::format(
        "restitution = {:.17g}\nfriction = {:.17g}\nrolling_friction = {:.17g}\n"
        "cohesion_energy_density = {:.17g}\n",
        p.restitution, p.friction, p.rolling_friction, p.cohesion_energy_density);
  };
  out += "[contact]\n" + pair(s.particle_particle);
  out += fmt::format("cohesion_model = {}\nrolling = {}\n", int(s.cohesion_model), int(s.rolling));
  out += "[contact.wall]\n" + pair(s.particle_wall);
  out += fmt::format("[fluid]\ndrag = {}\ndensity = {:.17g}\nviscosity = {:.17g}\n", s.drag,
                     s.fluid.density, s.fluid.viscosity);
  out += fmt::format(
      "[time]\nstep = {:.17g}\nstep_fraction = {:.17g}\nforce = {}\nmax_expected_speed = {:.17g}\n",
      s.time.step.value_or(0.0), s.time.step_fraction, s.time.force, s.time.max_expected_speed);
  out += fmt::format(
      "[fill]\ncount = {}\nheight = {:.17g}\nseed = {}\nsettle_kinetic_energy = {:.17g}\n"
      "max_settle_time = {:.17g}\n",
      s.fill.count, s.fill.height, s.fill.seed, s.fill.settle_kinetic_energy,
      s.fill.max_settle_time);
  // Written only when not the default, so that the cache keys of existing scenes stay the same.
  if (!s.fill.settle_with_cohesion) out += "settle_with_cohesion = false\n";
  if (s.fill.min_settle_fall_times != 2.0)
    out += fmt::format("min_settle_fall_times = {:.17g}\n", s.fill.min_settle_fall_times);
  const auto& d = s.discharge;
  out += fmt::format(
      "[discharge]\nend = \"{}\"\nmax_time = {:.17g}\nempty_fraction = {:.17g}\n"
      "stationary_duration = {:.17g}\nno_flow_velocity = {:.17g}\nno_flow_hold = {:.17g}\n",
      ToString(d.end), d.max_time, d.empty_fraction, d.stationary_duration, d.no_flow_velocity,
      d.no_flow_hold);
  const auto& o = s.output;
  std::string times;
  for (double t : o.field_times) times += fmt::format("{}{:.17g}", times.empty() ? "" : ", ", t);
  out += fmt::format(
      "[output]\ntimeseries_interval = {:.17g}\nsnapshot_interval = {:.17g}\nfield_times = [{}]\n"
      "checkpoint_interval = {:.17g}\nradial_bins = {}\nzone_height = {:.17g}\nfield_width = "
      "{:.17g}\n",
      o.timeseries_interval, o.snapshot_interval, times, o.checkpoint_interval, o.radial_bins,
      o.zone_height, o.field_width);
  return out;
}

}  // namespace silo::hopper
