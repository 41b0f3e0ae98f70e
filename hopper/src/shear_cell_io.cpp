#include "silo/hopper/shear_cell_io.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/core/input_table.hpp"
#include "silo/core/units.hpp"
#include "silo/core/validation.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

namespace {

std::string Array(const std::vector<double>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{:.9g}", i ? ", " : "", v[i]);
  return s + "]";
}

nlohmann::json RunJson(const ShearRun& r) {
  return {{"label", r.label},
          {"sigma_target", r.sigma_target},
          {"sigma", r.sigma},
          {"tau", r.tau},
          {"tau_over_sigma", r.sigma > 0 ? r.tau / r.sigma : 0.0},
          {"shear_speed", r.shear_speed},
          {"inertial_number", r.inertial_number},
          {"peak_strain", r.peak_strain},
          {"peak_inside", r.peak_inside},
          {"steady_drift", r.steady_drift},
          {"bulk_density", r.bulk_density},
          {"steps", r.steps},
          {"samples", r.curve.size()}};
}

}  // namespace

ShearCellScene ReadShearCellScene(const std::string& path) {
  const InputTable t = InputTable::ParseFile(path);
  const InputTable test = t.RequireTable("test");
  const std::string kind = test.RequireString("kind");
  if (kind != "shear_cell") test.Fail("kind", "must be \"shear_cell\" (the only test kind)");
  const std::string hopper_rel = t.RequireString("hopper_scene");
  std::filesystem::path hopper_path(hopper_rel);
  if (hopper_path.is_relative())
    hopper_path = std::filesystem::path(path).parent_path() / hopper_path;
  if (!std::filesystem::exists(hopper_path))
    t.Fail("hopper_scene", fmt::format("file {} does not exist (paths are relative to this file)",
                                       hopper_path.string()));
  const HopperScene hopper = ReadScene(hopper_path.string());

  ShearCellGeometry cell;
  if (const auto c = t.OptionalTable("cell")) {
    cell.width_diameters = c->GetDouble("width", cell.width_diameters);
    cell.height_diameters = c->GetDouble("height", cell.height_diameters);
    if (const auto n = c->OptionalInt("count", 1, 2'000'000))
      cell.count = static_cast<std::size_t>(*n);
    cell.seed = static_cast<std::uint64_t>(
        c->GetInt("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
    std::string message;
    if (!cell.IsValid(&message)) {
      const auto [field, rule] = SplitValidationMessage(message);
      c->Fail(field.substr(field.find('.') + 1), rule);
    }
  }
  ShearProcedure pr;
  const InputTable p = t.RequireTable("procedure");
  pr.pre_shear_stresses = p.GetDoubleArray("pre_shear_stresses");
  if (p.Has("shear_fractions")) pr.shear_fractions = p.GetDoubleArray("shear_fractions");
  pr.inertial_number = p.GetDouble("inertial_number", pr.inertial_number);
  pr.max_inertial_number = p.GetDouble("max_inertial_number", pr.max_inertial_number);
  pr.allow_fast_shear = p.GetBool("allow_fast_shear", pr.allow_fast_shear);
  pr.pre_shear_strain = p.GetDouble("pre_shear_strain", pr.pre_shear_strain);
  pr.failure_strain = p.GetDouble("failure_strain", pr.failure_strain);
  pr.samples_per_strain = p.GetDouble("samples_per_strain", pr.samples_per_strain);
  pr.smoothing_samples = p.GetDouble("smoothing_samples", pr.smoothing_samples);
  pr.servo_wave_times = p.GetDouble("servo_wave_times", pr.servo_wave_times);
  pr.servo_damping_ratio = p.GetDouble("servo_damping_ratio", pr.servo_damping_ratio);
  pr.relax_servo_times = p.GetDouble("relax_servo_times", pr.relax_servo_times);
  pr.compaction_speed =
      ReadQuantity(p, "compaction_speed", Dimension::kVelocity, pr.compaction_speed);
  pr.max_consolidation_time =
      ReadQuantity(p, "max_consolidation_time", Dimension::kTime, pr.max_consolidation_time);
  if (const auto w = t.OptionalTable("wall_test")) {
    pr.wall_stresses = w->GetDoubleArray("stresses");
    pr.wall_strain_per_point = w->GetDouble("strain_per_point", pr.wall_strain_per_point);
  }
  {
    std::string message;
    if (!pr.IsValid(&message)) {
      const auto [field, rule] = SplitValidationMessage(message);
      const std::string key = field.substr(field.find('.') + 1);
      if (field.starts_with("wall_test.") && t.OptionalTable("wall_test")) {
        const auto w = t.RequireTable("wall_test");
        if (w.Has(key)) w.Fail(key, rule);
      }
      if (p.Has(key)) p.Fail(key, rule);
      throw InputError(p.Where(), field, "", rule);
    }
  }
  ShearCellScene s = MakeShearCellScene(hopper, cell, pr);
  s.name = t.GetString("name", s.name);
  s.source = path;
  if (const auto c = t.OptionalTable("contact")) {
    if (const auto k =
            ReadOptionalQuantity(*c, "cohesion_energy_density", Dimension::kEnergyDensity)) {
      if (!(*k >= 0)) c->Fail("cohesion_energy_density", "must be >= 0 [J/m^3]");
      SetShearCellCohesion(s, *k);
    }
  }
  t.RejectUnknownKeys();
  RequireValid(s);
  return s;
}

void SetShearCellCohesion(ShearCellScene& scene, double k) {
  if (scene.particle_wall.cohesion_energy_density ==
      scene.particle_particle.cohesion_energy_density)
    scene.particle_wall.cohesion_energy_density = k;
  scene.particle_particle.cohesion_energy_density = k;
}

std::string ShearTestToml(const ShearTestResult& r) {
  std::string s = fmt::format(
      "# Virtual Jenike shear test of the DEM material (silo dem shear-test): {} bulk particles in "
      "a periodic\n"
      "# cell of width {:.4g} m, dt = {:.4g} s, largest inertial number {:.3g}, {:.4g} "
      "particle-steps.\n",
      r.bulk_particles, r.cell_width, r.time_step, r.max_inertial_number, r.particle_steps);
  for (const auto& w : r.warnings) s += "# warning: " + w + "\n";
  s += fmt::format("name = \"{}\"\nstress_unit = \"Pa\"\n", r.name);
  for (const auto& l : r.levels) {
    std::vector<double> sigma, tau;
    for (const auto& q : l.shear) {
      sigma.push_back(q.sigma);
      tau.push_back(q.tau);
    }
    s += fmt::format(
        "\n[[level]]\npre_shear_sigma = {:.9g}\npre_shear_tau = {:.9g}\nshear_sigma = "
        "{}\nshear_tau = {}\n",
        l.pre_shear.sigma, l.pre_shear.tau, Array(sigma), Array(tau));
    if (l.pre_shear.bulk_density > 0)
      s += fmt::format("bulk_density = {:.6g}\n", l.pre_shear.bulk_density);
  }
  if (!r.wall.empty()) {
    std::vector<double> sigma, tau;  // increasing sigma_w
    for (auto it = r.wall.rbegin(); it != r.wall.rend(); ++it) {
      sigma.push_back(it->sigma);
      tau.push_back(std::max(0.0, it->tau));
    }
    s += fmt::format("\n[wall]\nsigma = {}\ntau = {}\n", Array(sigma), Array(tau));
  }
  return s;
}

void WriteShearTestFile(const ShearTestResult& result, const std::string& path) {
  WriteFileAtomically(path, ShearTestToml(result));
}

std::vector<std::string> WriteShearCurves(const ShearTestResult& result, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  const auto write = [&](const ShearRun& run) {
    CsvWriter csv({"time", "displacement", "strain", "sigma", "tau", "gap"});
    for (const auto& p : run.curve)
      csv.AddRow({p.time, p.displacement, p.strain, p.sigma, p.tau, p.gap});
    const std::string name = run.label + ".csv";
    csv.Write((std::filesystem::path(dir) / name).string());
    files.push_back(name);
  };
  for (const auto& l : result.levels) {
    write(l.pre_shear);
    for (const auto& q : l.shear) write(q);
  }
  for (const auto& w : result.wall) write(w);
  return files;
}

std::string DescribeShearCellScene(const ShearCellScene& s) {
  const auto material = [](const dem::Material& m) {
    return fmt::format("E={:.17g} nu={:.17g} rho={:.17g}", m.youngs_modulus, m.poisson_ratio,
                       m.density);
  };
  const auto pair = [](const dem::PairProperties& p) {
    return fmt::format("e={:.17g} mu={:.17g} mu_r={:.17g} k={:.17g}", p.restitution, p.friction,
                       p.rolling_friction, p.cohesion_energy_density);
  };
  const ShearProcedure& p = s.procedure;
  std::string d;
  d += "particle " + material(s.particle_material) + "\nwall " + material(s.wall_material) + "\n";
  d += fmt::format("diameter {:.17g} {:.17g}\n", s.diameter_min, s.diameter_max);
  d += "particle_particle " + pair(s.particle_particle) + "\nparticle_wall " +
       pair(s.particle_wall) + "\n";
  d += fmt::format("cohesion_model {} rolling {}\n", int(s.cohesion_model), int(s.rolling));
  d += fmt::format("time step={:.17g} fraction={:.17g} force={} max_speed={:.17g}\n",
                   s.time.step.value_or(0.0), s.time.step_fraction, s.time.force,
                   s.time.max_expected_speed);
  d += fmt::format("cell width={:.17g} height={:.17g} count={} seed={}\n", s.cell.width_diameters,
                   s.cell.height_diameters, s.cell.count, s.cell.seed);
  d += "pre_shear_stresses " + Array(p.pre_shear_stresses) + "\nshear_fractions " +
       Array(p.shear_fractions) + "\n";
  d += fmt::format(
      "I={:.17g} I_max={:.17g} fast={} pre={:.17g} failure={:.17g} samples={:.17g} "
      "smoothing={:.17g}\n",
      p.inertial_number, p.max_inertial_number, p.allow_fast_shear, p.pre_shear_strain,
      p.failure_strain, p.samples_per_strain, p.smoothing_samples);
  d += fmt::format(
      "servo waves={:.17g} damping={:.17g} relax={:.17g} compaction={:.17g} "
      "consolidation={:.17g}\n",
      p.servo_wave_times, p.servo_damping_ratio, p.relax_servo_times, p.compaction_speed,
      p.max_consolidation_time);
  d += "wall_stresses " + Array(p.wall_stresses) +
       fmt::format(" strain {:.17g}\n", p.wall_strain_per_point);
  return d;
}

std::string ShearSummaryJson(const ShearCellScene& scene, const ShearTestResult& r) {
  nlohmann::json levels = nlohmann::json::array();
  for (const auto& l : r.levels) {
    nlohmann::json shear = nlohmann::json::array();
    for (const auto& q : l.shear) shear.push_back(RunJson(q));
    levels.push_back({{"pre_shear", RunJson(l.pre_shear)}, {"shear", shear}});
  }
  nlohmann::json wall = nlohmann::json::array();
  for (const auto& w : r.wall) wall.push_back(RunJson(w));
  const nlohmann::json j = {
      {"name", r.name},
      {"scene", scene.source},
      {"hopper_scene", scene.hopper_scene},
      {"cohesion_energy_density", scene.particle_particle.cohesion_energy_density},
      {"wall_cohesion_energy_density", scene.particle_wall.cohesion_energy_density},
      {"friction", scene.particle_particle.friction},
      {"diameter", scene.MeanDiameter()},
      {"bulk_particles", r.bulk_particles},
      {"wall_grains", r.wall_grains},
      {"cell_width", r.cell_width},
      {"time_step", r.time_step},
      {"inertial_number", scene.procedure.inertial_number},
      {"max_inertial_number", r.max_inertial_number},
      {"quasi_static", r.max_inertial_number <= kQuasiStaticInertialNumber * (1 + 1e-9)},
      {"particle_steps", r.particle_steps},
      {"wall_seconds", r.wall_seconds},
      {"levels", levels},
      {"wall_test", wall},
      {"warnings", r.warnings}};
  return j.dump(2) + "\n";
}

}  // namespace silo::hopper
