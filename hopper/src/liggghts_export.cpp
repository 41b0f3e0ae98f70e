#include "silo/hopper/liggghts_export.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "liggghts_deck_info.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"
#include "silo/hopper/hopper_builder.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

namespace {

// 1-based line of `key = ...` inside `[section]` of a TOML text (0 if not found), so that a
// refused feature names the line that asked for it.
int LineOf(const std::string& text, const std::string& section, const std::string& key) {
  std::istringstream in(text);
  std::string line, current;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    const std::string s = line.substr(first);
    if (s.starts_with("[")) {
      current = s.substr(1, s.find(']') - 1);
      continue;
    }
    if (current == section && s.starts_with(key) && s.find('=') != std::string::npos &&
        s.substr(0, s.find('=')).find_last_not_of(" \t") + 1 == key.size())
      return n;
  }
  return 0;
}

std::string G(double v) { return fmt::format("{:.10g}", v); }

// A triangle as ASCII STL; the normal is computed from the vertex order (LIGGGHTS recomputes it).
void AddTriangle(std::string& out, const double a[3], const double b[3], const double c[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]},
               v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  for (double& x : n) x = len > 0 ? x / len : 0.0;
  out += fmt::format("  facet normal {:.10g} {:.10g} {:.10g}\n    outer loop\n", n[0], n[1], n[2]);
  for (const double* p : {a, b, c})
    out += fmt::format("      vertex {:.12g} {:.12g} {:.12g}\n", p[0], p[1], p[2]);
  out += "    endloop\n  endfacet\n";
}

// A rectangle p0 + s u + t e_y, s in [0, length], t in [y0, y1], as two triangles.
void AddStrip(std::string& out, double x0, double z0, double x1, double z1, double y0, double y1) {
  const double a[3] = {x0, y0, z0}, b[3] = {x1, y0, z1}, c[3] = {x1, y1, z1}, d[3] = {x0, y1, z0};
  AddTriangle(out, a, b, c);
  AddTriangle(out, a, c, d);
}

std::string Solid(const std::string& name, const std::string& body) {
  return "solid " + name + "\n" + body + "endsolid " + name + "\n";
}

std::string CohesionName(dem::CohesionChoice c) {
  return c == dem::CohesionChoice::kSjkr2 ? "sjkr2" : c == dem::CohesionChoice::kSjkr ? "sjkr" : "";
}
std::string RollingName(dem::RollingChoice r) {
  return r == dem::RollingChoice::kConstantTorque   ? "cdt"
         : r == dem::RollingChoice::kElasticPlastic ? "epsd2"
                                                    : "";
}

bool Allowed(const LiggghtsExportOptions& o, const std::string& feature) {
  return std::find(o.allow_missing.begin(), o.allow_missing.end(), feature) !=
         o.allow_missing.end();
}

// Per-type-pair matrix of two atom types (1 particles, 2 walls): pp, pw, pw, pw (a wall-wall
// pair never meets).
std::string Pair2(double pp, double pw) {
  return fmt::format("{} {} {} {}", G(pp), G(pw), G(pw), G(pw));
}

// "constant A": A a finite area in (0, 1] m^2, as LIGGGHTS reads it (a text such as "constant nan"
// or "constant abc" was copied verbatim into in.silo).
bool ConstantAreaOk(const std::string& contact_area) {
  const std::string value = contact_area.substr(std::string("constant ").size());
  double area = 0;
  const auto r = std::from_chars(value.data(), value.data() + value.size(), area);
  return r.ec == std::errc() && r.ptr == value.data() + value.size() && std::isfinite(area) &&
         area > 0 && area <= 1.0;
}

// The deck's time step, from the materials and diameters, must be a step LIGGGHTS can take and
// silo can sample: finite, > 0 and no longer than a sampling interval (youngs_modulus = 1e-300
// wrote "timestep 1.4e148").
void CheckDeckTimeStep(const HopperScene& scene, double dt) {
  if (dt > 0 && dt <= scene.output.timeseries_interval) return;
  const dem::Material& m = scene.materials.at(scene.MaterialIndex(scene.particles.material));
  throw InputError(
      {scene.source, 0}, "material.youngs_modulus", fmt::format("{:g}", m.youngs_modulus),
      fmt::format("gives a time step of {:g} s (from the moduli, densities and diameters), which "
                  "must be > 0 and <= output.timeseries_interval = {:g} s: a material constant is "
                  "out of range",
                  dt, scene.output.timeseries_interval));
}

}  // namespace

bool LiggghtsExportOptions::IsValid(std::string* error) const {
  for (const auto& f : allow_missing)
    if (!Check(error, f == "drag", "allow_missing", f,
               "must be \"drag\" (the only feature that may be dropped)"))
      return false;
  const bool area_ok = contact_area.empty() || contact_area == "overlap" ||
                       contact_area == "projection" ||
                       (contact_area.starts_with("constant ") && ConstantAreaOk(contact_area));
  return Check(error, facets == 0 || (facets >= 6 && facets <= 100000), "facets", facets,
               "must be 0 (default) or in [6, 100000] sectors") &&
         Check(error, rings >= 0 && rings <= 100000, "rings", rings,
               "must be 0 (auto) or in [1, 100000]") &&
         Check(error, area_ok, "contact_area", contact_area,
               "must be empty, \"overlap\", \"projection\" or \"constant <area>\" with a finite "
               "area in (0, 1] m^2") &&
         Check(error, curvature_deg >= 0 && curvature_deg < 60, "curvature_deg", curvature_deg,
               "must be in [0, 60) degrees (0: LIGGGHTS' default)") &&
         Check(error, processes >= 1, "processes", processes, "must be >= 1") &&
         Check(error, threads >= 1, "threads", threads, "must be >= 1");
}

const std::string& LiggghtsDeck::File(const std::string& name) const {
  for (const auto& [n, content] : files)
    if (n == name) return content;
  throw Error("LIGGGHTS deck has no file " + name);
}

std::string FrustumStl(const std::string& name, double r0, double z0, double r1, double z1,
                       int sectors, int rings) {
  if (rings <= 0) {
    const double slant = std::hypot(r1 - r0, z1 - z0), width = kPi * (r0 + r1) / sectors;
    rings = std::max(1, static_cast<int>(std::lround(slant / width)));
  }
  std::string body;
  auto point = [&](int k, int j, double* p) {
    const double a = 2.0 * kPi * k / sectors, f = double(j) / rings;
    const double r = r0 + f * (r1 - r0);
    p[0] = r * std::cos(a);
    p[1] = r * std::sin(a);
    p[2] = z0 + f * (z1 - z0);
  };
  for (int j = 0; j < rings; ++j)
    for (int k = 0; k < sectors; ++k) {
      double p00[3], p01[3], p10[3], p11[3];
      point(k, j, p00);
      point(k + 1, j, p01);
      point(k, j + 1, p10);
      point(k + 1, j + 1, p11);
      // Counter-clockwise seen from the axis: the normals point inwards, to the particles.
      AddTriangle(body, p00, p11, p01);
      AddTriangle(body, p00, p10, p11);
    }
  return Solid(name, body);
}

LiggghtsDeck ExportLiggghtsDeck(const HopperScene& scene, const LiggghtsExportOptions& options) {
  RequireValid(options);
  RequireValid(scene);
  const std::string scene_text = scene.source.empty() ? std::string() : ReadFile(scene.source);
  LiggghtsDeck deck;

  // --- what LIGGGHTS cannot represent ----------------------------------------------------------
  if (scene.drag) {
    if (!Allowed(options, "drag"))
      throw InputError(
          {scene.source, LineOf(scene_text, "fluid", "model")}, "fluid.model",
          scene.fluid.density == kAirDensity ? "air" : "custom",
          "Kaskas air drag (paper Eqs. 7-9) needs CFD coupling (CFDEM), which LIGGGHTS 3.8 alone "
          "does not have: use fluid.model = \"none\", or export with --allow-missing drag");
    deck.missing.push_back(
        "drag: Kaskas air drag of the scene is not applied (LIGGGHTS 3.8 has no fluid "
        "without CFD coupling)");
  }

  // --- silo's own fill: the same particles at the same places -----------------------------------
  BuildLimits limits;
  limits.max_particle_steps = std::numeric_limits<double>::infinity();  // nothing is run here
  const HopperModel model = BuildHopper(scene, options.threads, "", limits);
  const dem::Particles& p = model.simulation->particles();
  const HopperGeometry& g = scene.geometry;
  const double dt = model.time_step.time_step;
  const double r_max = 0.5 * scene.particles.diameter_max;
  const double d_max = scene.particles.diameter_max;
  const int facets = options.facets > 0 ? options.facets : kDefaultLiggghtsFacets;
  deck.particles = p.size();
  CheckDeckTimeStep(scene, dt);
  deck.time_step = dt;

  // Steps as the run counts them (hopper_run.cpp): samples at whole multiples of the interval.
  auto steps_in = [&](double duration) {
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::round(duration / dt)));
  };
  LiggghtsDeckInfo info;
  info.time_step = dt;
  info.sample_steps = steps_in(scene.output.timeseries_interval);
  info.settle_chunk_steps = std::max<std::int64_t>(20, steps_in(2e-4));
  info.particles = p.size();
  info.insertion_top = model.insertion_top;
  info.wall_top = model.wall_top;
  info.facets = facets;
  info.rings = options.rings;
  info.processes = options.processes;
  info.contact_area = options.contact_area;
  info.curvature_deg = options.curvature_deg;
  info.missing = deck.missing;
  info.scene_file = scene.source;
  info.time_step_report = model.time_step;
  const double min_settle_time =
      scene.fill.min_settle_fall_times * std::sqrt(2.0 * model.insertion_top / kStandardGravity);
  const double settle_limit = std::max(scene.fill.max_settle_time, min_settle_time);
  const std::int64_t chunk = info.settle_chunk_steps;
  const std::int64_t min_settle_chunks =
      std::max<std::int64_t>(1, std::int64_t(std::ceil(min_settle_time / (dt * double(chunk)))));
  const std::int64_t max_settle_chunks = std::max<std::int64_t>(
      min_settle_chunks, std::int64_t(std::ceil(settle_limit / (dt * double(chunk)))));
  const std::int64_t check_steps = info.sample_steps * kLiggghtsSamplesPerCheck;
  const std::int64_t discharge_checks =
      std::int64_t(std::ceil((scene.discharge.max_time + 0.5 * scene.output.timeseries_interval) /
                             (dt * double(check_steps))));
  const std::int64_t empty_below =
      std::int64_t(std::ceil(scene.discharge.empty_fraction * double(p.size())));

  // --- box, walls -------------------------------------------------------------------------------
  const double reach = g.TopRadius() + 2.0 * d_max;
  const double zlo =
      -20.0 * r_max;  // the sink: silo removes particles 10 diameters below the outlet
  const double zhi = model.wall_top + 4.0 * d_max;
  const double ylo = g.IsSlot() ? -0.5 * g.depth : -reach, yhi = g.IsSlot() ? 0.5 * g.depth : reach;
  std::vector<std::pair<std::string, std::string>> meshes;  // (fix id, file) without the plug
  std::string plug_file;
  if (g.IsSlot()) {
    // Strips spanning the periodic depth and one diameter beyond it, so an atom just across the
    // periodic boundary (between re-neighbourings) still meets its wall.
    const double y0 = ylo - d_max, y1 = yhi + d_max;
    std::string walls;
    for (double side : {-1.0, 1.0}) {
      AddStrip(walls, side * g.OutletRadius(), 0.0, side * g.TopRadius(), g.cone_height, y0, y1);
      if (model.wall_top > g.cone_height)
        AddStrip(walls, side * g.TopRadius(), g.cone_height, side * g.TopRadius(), model.wall_top,
                 y0, y1);
    }
    deck.files.emplace_back("slot_walls.stl", Solid("slot_walls", walls));
    std::string plug;
    AddStrip(plug, -(g.OutletRadius() + 2 * r_max), 0.0, g.OutletRadius() + 2 * r_max, 0.0, y0, y1);
    deck.files.emplace_back("slot_plug.stl", Solid("slot_plug", plug));
    meshes.emplace_back("walls_slot", "slot_walls.stl");
    plug_file = "slot_plug.stl";
  } else {
    deck.files.emplace_back("cone.stl", FrustumStl("cone", g.OutletRadius(), 0.0, g.TopRadius(),
                                                   g.cone_height, facets, options.rings));
    meshes.emplace_back("cone", "cone.stl");
    if (model.wall_top > g.cone_height) {
      deck.files.emplace_back("cylinder.stl",
                              FrustumStl("cylinder", g.TopRadius(), g.cone_height, g.TopRadius(),
                                         model.wall_top, facets, options.rings));
      meshes.emplace_back("cylinder", "cylinder.stl");
    }
    // The plug: a square of two triangles under the outlet, half-width b/2 + one diameter (as
    // silo's plug disc of radius b/2 + d_max); a fan of many triangles around one vertex would
    // break LIGGGHTS' mesh rule of at most 5 neighbours per element.
    const double h = g.OutletRadius() + 2 * r_max;
    std::string plug;
    const double a[3] = {-h, -h, 0}, b[3] = {h, -h, 0}, c[3] = {h, h, 0}, d[3] = {-h, h, 0};
    AddTriangle(plug, a, b, c);
    AddTriangle(plug, a, c, d);
    deck.files.emplace_back("plug.stl", Solid("plug", plug));
    plug_file = "plug.stl";
  }

  // --- particles.data ---------------------------------------------------------------------------
  {
    std::string t = fmt::format(
        "LIGGGHTS data file written by silo dem export liggghts: the fill of scene {} ({} "
        "particles, seed {})\n\n",
        scene.name, p.size(), scene.fill.seed);
    t += fmt::format("{} atoms\n2 atom types\n\n", p.size());
    t +=
        fmt::format("{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\n",
                    -reach, reach, ylo, yhi, zlo, zhi);
    t += "Atoms\n\n";  // atom_style granular: id type diameter density x y z
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double density = p.mass[i] / (4.0 / 3.0 * kPi * std::pow(p.radius[i], 3));
      t += fmt::format("{} 1 {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[i] + 1,
                       2.0 * p.radius[i], density, p.x[i], p.y[i], p.z[i]);
    }
    deck.files.emplace_back("particles.data", std::move(t));
  }

  // --- in.silo ----------------------------------------------------------------------------------
  const dem::Material& mp = scene.materials[scene.MaterialIndex(scene.particles.material)];
  const dem::Material& mw = scene.materials[scene.MaterialIndex(scene.wall_material)];
  const auto& pp = scene.particle_particle;
  const auto& pw = scene.particle_wall;
  const std::string cohesion = CohesionName(scene.cohesion_model),
                    rolling = RollingName(scene.rolling);
  std::string model_words = "model hertz tangential history";
  if (!cohesion.empty()) model_words += " cohesion " + cohesion;
  if (!rolling.empty()) model_words += " rolling_friction " + rolling;
  std::string wall_keywords;
  if (!options.contact_area.empty()) wall_keywords += " contact_area " + options.contact_area;
  std::string mesh_keywords;
  if (options.curvature_deg > 0) mesh_keywords += " curvature " + G(options.curvature_deg);
  auto mesh_ids = [&](bool with_plug) {
    std::string ids;
    for (const auto& m : meshes) ids += " " + m.first;
    if (with_plug) ids += " plug";
    return fmt::format("n_meshes {} meshes{}", meshes.size() + (with_plug ? 1 : 0), ids);
  };
  auto cohesion_fix = [&](bool on) {
    return fmt::format(
        "fix m5 all property/global cohesionEnergyDensity peratomtypepair 2 {}\n",
        on ? Pair2(pp.cohesion_energy_density, pw.cohesion_energy_density) : Pair2(0, 0));
  };

  std::string in;
  in += fmt::format(
      "# LIGGGHTS 3.8 deck for the silo scene '{}' ({}), written by `silo dem export liggghts`.\n",
      scene.name, scene.source);
  in +=
      "# Run: ./run.sh N   (mpirun -np N liggghts -in in.silo); import: silo dem import liggghts . "
      "--out RUN\n";
  in += fmt::format(
      "# {} particles (silo's fill, seed {}), dt = {} s ({:.1f} % of the Rayleigh/Hertz bound {} "
      "s).\n",
      p.size(), scene.fill.seed, G(dt), 100.0 * model.time_step.fraction, G(model.time_step.bound));
  in += fmt::format(
      "# Walls: STL meshes, {} sectors around the axis, {} ring(s) along the slant; "
      "docs/liggghts.md says why.\n",
      g.IsSlot() ? 0 : facets,
      options.rings == 0 ? std::string("auto") : std::to_string(options.rings));
  if (deck.missing.empty()) in += "# Features of the scene not represented: none.\n";
  for (const auto& m : deck.missing) in += "# NOT REPRESENTED (--allow-missing): " + m + "\n";
  in +=
      "\n# --- system: SI units, granular atoms; walls are not periodic, a slot is periodic along "
      "y\n";
  in += "atom_style      granular\natom_modify     map array\n";
  in += fmt::format("boundary        f {} f\n", g.IsSlot() ? "p" : "f");
  in += "newton          off\ncommunicate     single vel yes\nunits           si\n\n";
  in += "# the fill of `silo dem run` (same seed, sizes, places); type 1 particles, type 2 walls\n";
  in += "read_data       particles.data\n\n";
  in += fmt::format(
      "# skin as silo's (a quarter of the largest diameter); mesh walls need bin lists\n");
  in += fmt::format("neighbor        {} bin\nneigh_modify    delay 0\n\n", G(0.25 * d_max));
  in += fmt::format(
      "# --- materials (fix property/global; pair values: particle-particle, particle-wall)\n");
  if (std::max(mp.youngs_modulus, mw.youngs_modulus) >
      1e9)  // global_properties.cpp: E <= 1e9 Pa in SI otherwise
    in += "hard_particles  yes   # LIGGGHTS refuses E > 1e9 Pa in SI units without it\n";
  in += fmt::format("fix m1 all property/global youngsModulus peratomtype {} {}\n",
                    G(mp.youngs_modulus), G(mw.youngs_modulus));
  in += fmt::format("fix m2 all property/global poissonsRatio peratomtype {} {}\n",
                    G(mp.poisson_ratio), G(mw.poisson_ratio));
  in += fmt::format("fix m3 all property/global coefficientRestitution peratomtypepair 2 {}\n",
                    Pair2(pp.restitution, pw.restitution));
  in += fmt::format("fix m4 all property/global coefficientFriction peratomtypepair 2 {}\n",
                    Pair2(pp.friction, pw.friction));
  if (!cohesion.empty()) {
    if (!scene.fill.settle_with_cohesion)
      in += "# settle_with_cohesion = false: k = 0 until the outlet opens\n";
    in += cohesion_fix(scene.fill.settle_with_cohesion);
  }
  if (!rolling.empty())
    in +=
        fmt::format("fix m6 all property/global coefficientRollingFriction peratomtypepair 2 {}\n",
                    Pair2(pp.rolling_friction, pw.rolling_friction));
  in +=
      "\n# --- contact law: Hertz + Tsuji damping, Mindlin history with Coulomb limit on the "
      "repulsive\n";
  in +=
      "# force (LIGGGHTS' default, tangential_reduce off, as silo's kRepulsiveForce), cohesion F = "
      "k A\n";
  in += fmt::format("pair_style gran {}\npair_coeff * *\n\n", model_words);
  in += fmt::format("timestep        {}\n", G(dt));
  in += fmt::format("fix gravi all gravity {} vector 0.0 0.0 -1.0\n\n", G(kStandardGravity));
  in += "# --- walls (type 2); the plug is its own mesh, removed when the outlet opens\n";
  for (const auto& [id, file] : meshes)
    in += fmt::format("fix {} all mesh/surface file {} type 2{}\n", id, file, mesh_keywords);
  in += fmt::format("fix plug all mesh/surface file {} type 2{}\n", plug_file, mesh_keywords);
  in += fmt::format("fix walls all wall/gran {} mesh {}{}\n\n", model_words, mesh_ids(true),
                    wall_keywords);
  in += "fix integr all nve/sphere\n";
  in += "compute erot all erotate/sphere\ncompute vz_mean all reduce ave vz\n";
  in += "thermo_style    custom step atoms ke c_erot c_vz_mean\n";
  in += fmt::format("thermo          {}\nthermo_modify   lost ignore norm no\n\n", chunk);
  in += "# --- settle: as silo, the kinetic energy per particle (translation + rotation) below\n";
  in += "# settle_kinetic_energy, checked every chunk once min_settle_fall_times free-fall times\n";
  in += "# from the insertion top have passed, at most max(max_settle_time, that time)\n";
  in += fmt::format("variable ke_per_particle equal (ke+c_erot)/atoms\nvariable settled equal 0\n");
  in += fmt::format("run             {}\n", min_settle_chunks * chunk);
  in += fmt::format("variable settle_i loop {}\n",
                    std::max<std::int64_t>(1, max_settle_chunks - min_settle_chunks));
  in += "label settle\n";
  in += fmt::format(
      "  if \"${{ke_per_particle}} < {}\" then \"variable settled equal 1\" \"jump SELF "
      "settled\"\n",
      G(scene.fill.settle_kinetic_energy));
  in += fmt::format("  run {} pre no post no\n  next settle_i\n  jump SELF settle\nlabel settled\n",
                    chunk);
  in += fmt::format(
      "if \"${{settled}} == 0 && ${{ke_per_particle}} < {}\" then \"variable settled equal 1\"\n",
      G(scene.fill.settle_kinetic_energy));
  in += "print \"${settled}\" file settled.txt\n\n";
  in +=
      "# --- open the outlet at the next multiple of the sample interval (t = 0 of the "
      "discharge)\n";
  in += fmt::format("variable open_at equal ceil(step/{0})*{0}\n", info.sample_steps);
  in += "run             ${open_at} upto\n";
  in += "print \"${open_at}\" file open_step.txt\n";
  if (!cohesion.empty() && !scene.fill.settle_with_cohesion)
    in += "unfix m5\n" + cohesion_fix(true);
  in += "unfix walls\nunfix plug\n";
  in += fmt::format("fix walls all wall/gran {} mesh {}{}\n\n", model_words, mesh_ids(false),
                    wall_keywords);
  in += "# --- discharge: one frame per sample interval for `silo dem import liggghts`\n";
  in += fmt::format(
      "dump frames all custom {} frames/frame_*.dump id type x y z vx vy vz omegax omegay omegaz "
      "radius mass\n",
      info.sample_steps);
  in += "dump_modify frames sort id\n";
  in += fmt::format(
      "variable n_left equal atoms\nvariable v_mean equal -c_vz_mean\nvariable held equal 0\n");
  in += fmt::format("thermo          {}\n", check_steps);
  in += fmt::format("run             {}\n", check_steps);
  in += fmt::format("variable discharge_i loop {}\nlabel discharge\n",
                    std::max<std::int64_t>(1, discharge_checks - 1));
  in += "  if \"${n_left} == 0\" then \"jump SELF discharged\"\n";
  if (scene.discharge.end == DischargeEnd::kEmpty)
    in += fmt::format("  if \"${{n_left}} < {}\" then \"jump SELF discharged\"\n", empty_below);
  if (scene.discharge.end != DischargeEnd::kTime) {
    // The paper's no-flow criterion (mean axial velocity of all particles below no_flow_velocity
    // for no_flow_hold) on the check interval; the import decides on every sample.
    const std::int64_t hold_checks =
        std::int64_t(std::ceil(scene.discharge.no_flow_hold / (dt * double(check_steps)))) + 1;
    in += fmt::format(
        "  if \"${{v_mean}} < {} && ${{n_left}} >= {}\" then \"variable held equal ${{held}}+1\" "
        "else \"variable held equal 0\"\n",
        G(scene.discharge.no_flow_velocity), empty_below);
    in += fmt::format("  if \"${{held}} > {}\" then \"jump SELF discharged\"\n", hold_checks);
  }
  in += fmt::format(
      "  run {} pre no post no\n  next discharge_i\n  jump SELF discharge\nlabel discharged\n",
      check_steps);
  in += "print \"done\" file done.txt\n";
  deck.files.emplace(deck.files.begin(), "in.silo", std::move(in));

  // --- run.sh -----------------------------------------------------------------------------------
  std::string sh = "#!/usr/bin/env bash\n";
  sh += fmt::format(
      "# Runs the LIGGGHTS deck of scene '{}': ./run.sh [N] with N MPI processes (default {}).\n",
      scene.name, options.processes);
  sh +=
      "# N = 1 runs liggghts directly; N > 1 runs `mpirun -np N liggghts -in in.silo` (extra "
      "mpirun flags in\n";
  sh +=
      "# $MPIRUN_FLAGS, e.g. --oversubscribe or a hostfile). Writes log.liggghts, screen.txt, "
      "frames/,\n";
  sh +=
      "# wall_time.json. Packages: liggghts and openmpi-bin (Debian; scripts/setup installs "
      "them).\n";
  sh += "set -euo pipefail\ncd \"$(dirname \"$0\")\"\n";
  sh += fmt::format("np=\"${{1:-{}}}\"\n", options.processes);
  sh +=
      "[[ \"$np\" =~ ^[1-9][0-9]*$ ]] || { echo \"run.sh: process count '$np' must be a positive "
      "integer\" >&2; exit 2; }\n";
  sh += "liggghts=\"${LIGGGHTS:-liggghts}\"\n";
  sh +=
      "command -v \"$liggghts\" >/dev/null || { echo \"run.sh: '$liggghts' not found: install the "
      "Debian package liggghts (apt-get install liggghts)\" >&2; exit 127; }\n";
  sh += "if (( np > 1 )); then\n";
  sh +=
      "  command -v mpirun >/dev/null || { echo \"run.sh: mpirun not found: install the Debian "
      "package openmpi-bin (apt-get install openmpi-bin)\" >&2; exit 127; }\n";
  sh += "  launch=(mpirun ${MPIRUN_FLAGS:-} -np \"$np\")\n";
  sh += "  [[ \"$(id -u)\" == 0 ]] && launch+=(--allow-run-as-root)\n";
  sh += "else\n  launch=()\nfi\n";
  sh +=
      "rm -rf frames && mkdir -p frames\nrm -f settled.txt open_step.txt done.txt wall_time.json\n";
  sh += "start=$(date +%s.%N)\n";
  sh += "# Screen output goes to a file: LIGGGHTS 3.8's mesh walls crash with `-screen none`.\n";
  sh +=
      "status=0\n\"${launch[@]}\" \"$liggghts\" -in in.silo -echo none -log log.liggghts > "
      "screen.txt 2>&1 || status=$?\n";
  sh += "end=$(date +%s.%N)\n";
  sh +=
      "# A run that stopped early (a signal, an abort LIGGGHTS reports as success) has no "
      "done.txt.\n";
  sh += "if (( status == 0 )) && [[ ! -e done.txt ]]; then status=1; fi\n";
  sh +=
      "printf '{\"processes\": %d, \"wall_time_s\": %s, \"exit_status\": %d}\\n' \"$np\" \"$(awk "
      "-v a=\"$start\" -v b=\"$end\" 'BEGIN{print b-a}')\" \"$status\" > wall_time.json\n";
  sh +=
      "if (( status != 0 )); then echo \"run.sh: liggghts failed (exit $status); last lines of "
      "screen.txt:\" >&2; tail -n 20 screen.txt >&2; fi\n";
  sh += "exit $status\n";
  deck.files.insert(deck.files.begin() + 1, {"run.sh", std::move(sh)});

  deck.files.emplace_back("scene.toml", scene_text.empty() ? DescribeScene(scene) : scene_text);
  deck.files.emplace_back("silo_deck.json", DeckInfoJson(info));
  return deck;
}

void WriteLiggghtsDeck(const LiggghtsDeck& deck, const std::string& dir) {
  std::filesystem::create_directories(dir);
  for (const auto& [name, content] : deck.files) {
    const std::string path = dir + "/" + name;
    WriteFileAtomically(path, content);
    if (name.ends_with(".sh") && ::chmod(path.c_str(), 0755) != 0)
      throw Error("cannot make " + path + " executable");
  }
}

}  // namespace silo::hopper
