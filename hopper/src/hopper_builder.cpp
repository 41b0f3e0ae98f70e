#include "silo/hopper/hopper_builder.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "silo/analysis/vtk_writer.hpp"
#include "silo/core/error.hpp"
#include "silo/dem/insertion.hpp"
#include "silo/dem/time_step.hpp"
#include "slot_hopper.hpp"

namespace silo::hopper {

namespace {

constexpr double kSettledSolidFraction = 0.58;    // random loose-to-close packing of spheres
constexpr double kInsertionSolidFraction = 0.25;  // random sequential insertion fills easily

// Volume of the hopper (cone, then cylinder; or the slot) between z = 0 and z = h [m^3].
double HopperVolume(const HopperGeometry& g, double h) {
  if (g.IsSlot()) return slot::Volume(g, h);
  const double r0 = g.OutletRadius(), t = std::tan(g.half_angle);
  const double hc = std::min(h, g.cone_height);
  const double r1 = r0 + hc * t;
  double v = std::numbers::pi * hc / 3.0 * (r0 * r0 + r0 * r1 + r1 * r1);
  if (h > g.cone_height)
    v += std::numbers::pi * g.TopRadius() * g.TopRadius() * (h - g.cone_height);
  return v;
}

double MeanParticleVolume(const ParticleSpec& p) {
  // E[d^3] for d uniform on [a, b] is (b^4 - a^4) / (4 (b - a)); d^3 for a monodisperse size.
  const double a = p.diameter_min, b = p.diameter_max;
  const double d3 = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  return std::numbers::pi / 6.0 * d3;
}

// Insertion of the fill, cone or slot: the scene's sizes, density and seed; a clearance of 2 % of
// the smallest radius so inserted spheres start apart.
dem::InsertionOptions FillOptions(const HopperScene& scene, std::uint16_t particle_id, double r_min,
                                  double r_max) {
  dem::InsertionOptions ins;
  ins.radius_min = r_min;
  ins.radius_max = r_max;
  ins.density = scene.materials[particle_id].density;
  ins.material = particle_id;
  ins.clearance = 0.02 * r_min;
  ins.seed = scene.fill.seed;
  ins.max_attempts = 2000;
  return ins;
}

// The last step of either builder: every requested particle must have found a place.
HopperModel Initialized(HopperModel model, const HopperScene& scene, std::size_t inserted) {
  if (inserted < model.requested_particles)
    throw Error(fmt::format("{}: only {} of {} particles could be inserted without overlap",
                            scene.source, inserted, model.requested_particles));
  model.simulation->Initialize();
  model.time_step = model.simulation->time_step_report();
  return model;
}

// The settle phase runs at most this long: max_settle_time, or twice the free-fall time through
// the insertion region if longer (hopper_run.cpp).
double SettleLimit(const HopperScene& scene, double insertion_top) {
  return std::max(scene.fill.max_settle_time, 2.0 * std::sqrt(2.0 * insertion_top / 9.80665));
}

// Stops the fill (silo::Interrupted) if a stop was requested while it ran.
void ThrowIfStopped(const dem::InsertionResult& r, const HopperScene& scene) {
  if (r.stopped)
    throw Interrupted(scene.source + ": stopped by signal during the fill (nothing to resume)");
}

}  // namespace

double EstimateParticleSteps(const HopperScene& scene, std::size_t particles, double time_step,
                             double insertion_top) {
  return double(particles) * (SettleLimit(scene, insertion_top) + scene.discharge.max_time) /
         time_step;
}

std::size_t EstimateParticleCount(const HopperScene& s, double height) {
  return static_cast<std::size_t>(kSettledSolidFraction * HopperVolume(s.geometry, height) /
                                  MeanParticleVolume(s.particles));
}

std::vector<std::pair<double, double>> HopperProfile(const HopperScene& s, double wall_top) {
  const HopperGeometry& g = s.geometry;
  std::vector<std::pair<double, double>> profile = {{g.OutletRadius(), 0.0},
                                                    {g.TopRadius(), g.cone_height}};
  if (wall_top > g.cone_height) profile.emplace_back(g.TopRadius(), wall_top);
  return profile;
}

void WriteHopperVtp(const std::string& path, const HopperScene& scene, double wall_top) {
  const HopperGeometry& g = scene.geometry;
  if (g.IsSlot())
    analysis::WriteExtrudedProfilesVtp(path, slot::WallProfiles(g, wall_top), -0.5 * g.depth,
                                       0.5 * g.depth);
  else
    analysis::WriteRevolvedSurfaceVtp(path, HopperProfile(scene, wall_top));
}

HopperModel BuildHopper(const HopperScene& scene, int threads, const std::string& failure_dump_path,
                        const BuildLimits& limits) {
  RequireValid(scene);
  const HopperGeometry& g = scene.geometry;
  HopperModel model;

  dem::MaterialTable materials;
  const auto particle_id =
      static_cast<std::uint16_t>(scene.MaterialIndex(scene.particles.material));
  const auto named_wall_id = static_cast<std::uint16_t>(scene.MaterialIndex(scene.wall_material));
  for (const auto& m : scene.materials) materials.Add(m, scene.particle_particle);
  materials.SetPair(particle_id, particle_id, scene.particle_particle);
  // Walls of the particles' own material with their own [contact.wall] values: the walls get a
  // copy of the material, so that the particle-wall pair can differ from the particle pair.
  auto wall_id = named_wall_id;
  if (wall_id == particle_id && !(scene.particle_wall == scene.particle_particle)) {
    dem::Material copy = scene.materials[particle_id];
    copy.name += " (walls)";
    wall_id = materials.Add(copy, scene.particle_particle);
  }
  if (wall_id != particle_id) materials.SetPair(particle_id, wall_id, scene.particle_wall);
  materials.Finalize();

  // Time step from the bounds of the smallest particle pair.
  const double r_min = 0.5 * scene.particles.diameter_min,
               r_max = 0.5 * scene.particles.diameter_max;
  {
    dem::Particles probe;
    const double rho = scene.materials[particle_id].density;
    probe.Add({0, 0, 0}, r_min, rho, particle_id);
    probe.Add({4 * r_max, 0, 0}, r_min, rho, particle_id);
    dem::Walls none;
    const dem::TimeStepReport bounds =
        dem::ComputeTimeStepBounds(probe, materials, none, scene.time.max_expected_speed, 1.0);
    model.time_step.time_step = scene.time.step.value_or(scene.time.step_fraction * bounds.bound);
  }

  dem::SimulationOptions options;
  options.time_step = model.time_step.time_step;
  options.threads = threads;
  options.cohesion = scene.cohesion_model;
  options.rolling = scene.rolling;
  options.drag = scene.drag;
  options.fluid = scene.fluid;
  options.max_expected_speed = scene.time.max_expected_speed;
  options.force_time_step = scene.time.force;
  options.watchdog.failure_dump_path = failure_dump_path;

  // Particles to insert and the height of insertion region needed at a loose solid fraction.
  model.requested_particles =
      scene.fill.count > 0 ? scene.fill.count : EstimateParticleCount(scene, scene.fill.height);
  const double hopper_height = g.cone_height + g.cylinder_height;
  const double particles_volume =
      double(model.requested_particles) * MeanParticleVolume(scene.particles);
  if (particles_volume > kSettledSolidFraction * HopperVolume(g, hopper_height))
    throw Error(fmt::format(
        "{}: {} particles do not fit the hopper (capacity about {} at solid fraction {})",
        scene.source, model.requested_particles, EstimateParticleCount(scene, hopper_height),
        kSettledSolidFraction));
  double top = g.cone_height;
  while (kInsertionSolidFraction * HopperVolume(g, top) < particles_volume) top *= 1.05;
  model.insertion_top = top;
  model.wall_top = std::max(hopper_height, top + 2 * r_max);
  // Refused before the fill: a scene that cannot finish (dt far below the bound, a fill or a
  // discharge far beyond any run) is reported now, not after days.
  const double cost =
      EstimateParticleSteps(scene, model.requested_particles, options.time_step, top);
  if (!(cost <= limits.max_particle_steps))
    throw InvalidParameters(fmt::format(
        "{}: the run needs about {:.3g} particle-steps ({} particles x {:.3g} steps of dt = {:.3g} "
        "s for settling "
        "up to {:.3g} s and discharging up to {:.3g} s): more than the limit {:.3g} (about a month "
        "on one core); "
        "coarsen the scene or run with --force",
        scene.source, cost, model.requested_particles,
        cost / std::max<double>(1, double(model.requested_particles)), options.time_step,
        SettleLimit(scene, top), scene.discharge.max_time, limits.max_particle_steps));

  // Removal below the outlet: particles that fell 10 diameters are discharged.
  const double reach = g.TopRadius() + 0.1;
  options.removal.enabled = true;
  options.removal.lo = {-reach, -reach, -20.0 * r_max};
  options.removal.hi = {reach, reach,
                        1e3};  // only the bottom face matters: the sink below the outlet
  // They leave at the next list build, which the falling stream brings every ~40 steps; 1000
  // steps is only the latest (a discharge removed at a forced build every 50 steps ran 20 %
  // slower on two threads; docs/dem.md, eleventh pass).
  options.removal.check_interval = 1000;
  if (g.IsSlot()) options.periodic = slot::PeriodicBox(g);  // the removal box then ignores y

  model.simulation = std::make_unique<dem::Simulation>(std::move(materials), options);
  dem::Simulation& sim = *model.simulation;
  if (g.IsSlot()) {
    model.plug = slot::AddConvergingWallsAndPlug(sim.walls(), g, r_max, wall_id);
    dem::InsertionOptions ins = FillOptions(scene, particle_id, r_min, r_max);
    ins.stop_requested = limits.stop_requested;
    bool stopped = false;
    const std::size_t inserted =
        slot::Fill(sim.particles(), g, ins, model.requested_particles, r_max, &top, &stopped);
    if (stopped)
      throw Interrupted(scene.source + ": stopped by signal during the fill (nothing to resume)");
    model.insertion_top = top;
    model.wall_top = std::max(hopper_height, top + 2 * r_max);
    if (model.wall_top > g.cone_height)
      slot::AddVerticalWalls(sim.walls(), g, model.wall_top, wall_id);
    return Initialized(std::move(model), scene, inserted);
  }
  dem::ConeFrustumWall cone;
  cone.z_bottom = 0.0;
  cone.z_top = g.cone_height;
  cone.r_bottom = g.OutletRadius();
  cone.r_top = g.TopRadius();
  cone.bottom_edge = false;  // the plug closes it; OpenOutlet() switches the rim on
  cone.top_edge = false;
  cone.material = wall_id;
  model.plug.outlet_walls = {sim.walls().Add(cone, "cone")};
  dem::DiscWall plug;
  plug.centre = {0, 0, 0};
  plug.normal = {0, 0, 1};
  plug.outer_radius = g.OutletRadius() + 2 * r_max;
  plug.inner_radius = 0.0;
  plug.outer_edge = false;
  plug.inner_edge = false;
  plug.material = wall_id;
  model.plug.plug_wall = sim.walls().Add(plug, "outlet plug");

  // Insertion: the cone part and the cylinder part as separate frusta, kept one radius (plus the
  // cone's slant) away from the walls.
  const double t = std::tan(g.half_angle);
  const double margin = r_max / std::cos(g.half_angle) + 0.05 * r_max;
  dem::InsertionOptions ins = FillOptions(scene, particle_id, r_min, r_max);
  ins.stop_requested = limits.stop_requested;
  std::size_t inserted = 0;
  auto insert = [&](double z0, double z1, double rb, double rt) {
    if (inserted >= model.requested_particles || z1 <= z0 || rb <= 0 || rt <= 0) return;
    dem::InsertionRegion region;
    region.shape = dem::InsertionRegion::Shape::kFrustum;
    region.z_bottom = z0;
    region.z_top = z1;
    region.r_bottom = rb;
    region.r_top = rt;
    ins.count = model.requested_particles - inserted;
    const dem::InsertionResult r = dem::InsertParticles(sim.particles(), region, ins);
    ThrowIfStopped(r, scene);
    inserted += r.inserted;
    ins.seed += 7919;  // next region draws other numbers, reproducibly
  };
  const double z_cone_top = std::min(top, g.cone_height);
  insert(r_max, z_cone_top, g.OutletRadius() + r_max * t - margin,
         g.OutletRadius() + z_cone_top * t - margin);
  insert(g.cone_height + r_max, top, g.TopRadius() - margin, g.TopRadius() - margin);
  // Random sequential insertion jams below its nominal density in narrow regions: add slabs of
  // cylinder above until all particles are in (bounded: at most 20 more hopper heights).
  const double slab = 0.25 * std::max(g.cone_height, 10 * r_max);
  for (int k = 0; k < 80 && inserted < model.requested_particles; ++k) {
    const double z0 = std::max(top, g.cone_height) + r_max;
    insert(z0, z0 + slab, g.TopRadius() - margin, g.TopRadius() - margin);
    top = z0 + slab;
  }
  model.insertion_top = top;
  model.wall_top = std::max(hopper_height, top + 2 * r_max);
  if (model.wall_top > g.cone_height)
    sim.walls().Add(
        dem::MakeCylinderWall(0, 0, g.TopRadius(), g.cone_height, model.wall_top, wall_id),
        "cylinder");
  return Initialized(std::move(model), scene, inserted);
}

}  // namespace silo::hopper
