// silo dem: the DEM core's user-facing measurements.
//   silo dem contact-curve: force-displacement curves of a two-sphere contact (paper Fig. 1)
//   silo dem bench:         throughput of the solver on a benchmark scene
// (`silo dem run`, the hopper discharge, is issue 5's.)
#include <fmt/format.h>
#include <omp.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common_options.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/dem/benchmark_scene.hpp"
#include "silo/dem/contact_curve.hpp"

namespace silo::cli {
namespace {

struct CurveFlags {
  dem::ContactCurveOptions options;
  std::string model = "sjkr";
  std::string csv;
  bool json = false;
};

void RunContactCurve(CurveFlags f) {
  f.options.model = f.model == "sjkr2" ? dem::CohesionChoice::kSjkr2 : dem::CohesionChoice::kSjkr;
  std::string error;
  if (!f.options.IsValid(&error)) throw InputError({}, "contact-curve", "", error);
  const auto curve = dem::ComputeContactCurve(f.options);
  CsvWriter csv({"cohesion_energy_density", "branch", "overlap", "normal_force", "elastic_force",
                 "damping_force", "cohesion_force"});
  for (const auto& p : curve)
    csv.AddRow({p.cohesion, static_cast<double>(p.branch), p.overlap, p.normal_force,
                p.elastic_force, p.damping_force, p.cohesion_force});
  csv.Write(f.csv);
  // Per cohesion level: the force at the largest overlap and the most attractive force.
  nlohmann::json levels = nlohmann::json::array();
  for (double k : f.options.cohesion) {
    double peak = 0.0, most_attractive = 0.0;
    for (const auto& p : curve) {
      if (p.cohesion != k) continue;
      peak = std::max(peak, p.normal_force);
      most_attractive = std::min(most_attractive, p.normal_force);
    }
    levels.push_back({{"cohesion_energy_density", k},
                      {"peak_normal_force", peak},
                      {"most_attractive_force", most_attractive}});
  }
  if (f.json) {
    const nlohmann::json j = {
        {"csv", f.csv},
        {"points", curve.size()},
        {"model", f.model},
        {"youngs_modulus", f.options.material.youngs_modulus},
        {"poisson_ratio", f.options.material.poisson_ratio},
        {"diameter", f.options.diameter},
        {"max_overlap", f.options.max_overlap_fraction * 0.5 * f.options.diameter},
        {"levels", levels}};
    PrintJson(j);
    return;
  }
  std::cout << fmt::format("contact curve ({}), d = {:.4g} m, E = {:.4g} Pa, nu = {:.3g}\n",
                           f.model, f.options.diameter, f.options.material.youngs_modulus,
                           f.options.material.poisson_ratio);
  for (const auto& l : levels)
    std::cout << fmt::format(
        "  k = {:.4g} J/m^3: F at delta_max {:.4g} N, most attractive {:.4g} N\n",
        l["cohesion_energy_density"].get<double>(), l["peak_normal_force"].get<double>(),
        l["most_attractive_force"].get<double>());
  std::cout << fmt::format("  wrote {} ({} rows)\n", f.csv, curve.size());
}

struct BenchFlags {
  dem::BenchmarkOptions options;
  std::string scene = "packing";
  std::string prefetch = "auto";
  std::string adapt_threads = "on";
  std::string liggghts_data;
  bool json = false;
};

void RunBench(BenchFlags f) {
  f.options.prefetch = f.prefetch == "on"    ? dem::PrefetchPolicy::kAlways
                       : f.prefetch == "off" ? dem::PrefetchPolicy::kNever
                                             : dem::PrefetchPolicy::kAuto;
  f.options.adapt_threads = f.adapt_threads == "on";
  f.options.scene = f.scene == "hopper" ? dem::BenchmarkOptions::Scene::kHopper
                                        : dem::BenchmarkOptions::Scene::kPacking;
  std::string error;
  if (!f.options.IsValid(&error)) throw InputError({}, "bench", "", error);
  nlohmann::json j;
  if (!f.liggghts_data.empty()) {
    auto sim = dem::MakeBenchmarkScene(f.options);
    dem::Vec3 lo, hi;
    dem::SceneBox(*sim, f.options, &lo, &hi);
    dem::WriteLiggghtsData(*sim, lo, hi, f.liggghts_data);
    j["liggghts_data"] = f.liggghts_data;
    j["box"] = {lo.x, hi.x, lo.y, hi.y, lo.z, hi.z};
    if (f.options.scene == dem::BenchmarkOptions::Scene::kHopper) {
      const dem::HopperGeometry g = dem::BenchmarkHopperGeometry(f.options);
      j["hopper"] = {{"r_bottom", g.r_bottom},
                     {"r_top", g.r_top},
                     {"cone_height", g.cone_height},
                     {"sink_z", g.sink_z}};
    }
  }
  const dem::BenchmarkResult r = dem::RunBenchmark(f.options);
  j.update({{"scene", f.scene},
            {"particles", r.particles},
            {"threads", r.threads},
            {"steps", r.steps},
            {"time_step", f.options.time_step},
            {"skin", f.options.skin},
            {"wall_seconds", r.wall_seconds},
            {"particle_steps_per_second", r.particle_steps_per_second},
            {"bytes_per_particle", r.bytes_per_particle},
            {"contacts_per_particle", r.contacts_per_particle},
            {"rebuilds", r.rebuilds},
            {"sorts", r.sorts},
            {"prefetch", r.prefetching},
            {"adapt_threads", f.options.adapt_threads},
            {"barrier_spin", f.options.barrier_spin},
            {"step_threads", r.step_threads},
            {"thread_switches", r.thread_switches},
            {"one_thread_steps", r.one_thread_steps},
            {"translational_energy", r.translational_energy},
            {"rayleigh_time", r.time_step.rayleigh_time},
            {"hertz_time", r.time_step.hertz_time},
            {"time_step_fraction", r.time_step.fraction},
            {"impact_stiffness", r.time_step.impact_stiffness}});
  if (f.json) {
    PrintJson(j);
    return;
  }
  std::cout << fmt::format("silo dem bench: {} scene, {} particles, {} thread(s), {} steps\n",
                           f.scene, r.particles, r.threads, r.steps);
  std::cout << fmt::format(
      "  {:.4g} particle-steps/s ({:.3g} s), {:.0f} bytes/particle, "
      "{:.2f} contacts/particle, {} list builds ({} sorted), prefetch {}\n",
      r.particle_steps_per_second, r.wall_seconds, r.bytes_per_particle, r.contacts_per_particle,
      r.rebuilds, r.sorts, r.prefetching ? "on" : "off");
  std::cout << fmt::format(
      "  dt = {:.3g} s = {:.1f} % of min(Rayleigh {:.3g} s, Hertz {:.3g} s); "
      "k_n at impact {:.3g} N/m\n",
      f.options.time_step, 100.0 * r.time_step.fraction, r.time_step.rayleigh_time,
      r.time_step.hertz_time, r.time_step.impact_stiffness);
}

}  // namespace

void RegisterDemCommand(CLI::App& app) {
  CLI::App* dem = app.add_subcommand(
      "dem", "Discrete element method core: contact curves and solver benchmark (SI units).");
  dem->require_subcommand(1);

  auto curve = std::make_shared<CurveFlags>();
  CLI::App* c = dem->add_subcommand(
      "contact-curve",
      "Normal force vs overlap of two equal spheres (the paper's Fig. 1): Hertz + Tsuji damping\n"
      "minus cohesion k A, loading then unloading at constant speed, one curve per k.\n"
      "Defaults: the paper's Table 1 as printed (E = 3000 GPa, G = 1064 GPa -> nu = 0.41,\n"
      "rho = 1190 kg/m^3, d = 0.5 mm, e = 0.85).\n"
      "CSV columns: cohesion_energy_density [J/m^3], branch [0 loading, 1 unloading],\n"
      "overlap [m], normal_force [N, > 0 repulsive], elastic_force [N], damping_force [N],\n"
      "cohesion_force [N, attractive magnitude].");
  c->add_option("--cohesion", curve->options.cohesion,
                "cohesion energy densities k, comma-separated [J/m^3] (default 0.2e6,1e6,3.3e6)")
      ->delimiter(',');
  c->add_option("--csv", curve->csv, "output CSV file (written atomically)")->required();
  c->add_option("--model", curve->model, "cohesion area: sjkr (intersection circle) or sjkr2")
      ->check(CLI::IsMember({"sjkr", "sjkr2"}));
  c->add_option("--youngs-modulus", curve->options.material.youngs_modulus,
                "Young's modulus E [Pa] (default 3e12, Table 1 as printed)");
  c->add_option("--poisson-ratio", curve->options.material.poisson_ratio,
                "Poisson ratio nu [-] (default 0.41 = E/(2G) - 1)");
  c->add_option("--density", curve->options.material.density, "particle density [kg/m^3]");
  c->add_option("--diameter", curve->options.diameter, "sphere diameter d [m] (default 5e-4)");
  c->add_option("--restitution", curve->options.restitution, "restitution e [-] in (0, 1]");
  c->add_option("--max-overlap-fraction", curve->options.max_overlap_fraction,
                "largest overlap as a fraction of the radius [-] (default 0.002)");
  c->add_option("--speed", curve->options.speed,
                "approach/separation speed for the damping term [m/s] (default 0.01)");
  c->add_option("--points", curve->options.points, "points per branch (default 200)");
  AddJsonFlag(*c, curve->json, "print a JSON summary");
  SetRun(*c, curve, RunContactCurve);

  auto bench = std::make_shared<BenchFlags>();
  CLI::App* b = dem->add_subcommand(
      "bench",
      "Throughput of the DEM solver: Hertz-Mindlin with history and sjkr cohesion, d = 1 mm,\n"
      "E = 5e7 Pa, dt = 2e-6 s. Scenes: packing (dense FCC packing in a box, settling) or\n"
      "hopper (conical hopper discharging). Reports particle-steps per second and memory.\n"
      "JSON keys: particle_steps_per_second, bytes_per_particle, particles, threads, ...");
  b->add_option("--particles", bench->options.particles, "number of spheres N (default 20000)");
  AddThreadsOption(*b, bench->options.threads, "OpenMP threads (default 1)");
  b->add_option("--steps", bench->options.steps, "timed steps (default 200)");
  b->add_option("--warmup", bench->options.warmup_steps, "untimed steps first (default 20)");
  b->add_option("--scene", bench->scene, "packing or hopper")
      ->check(CLI::IsMember({"packing", "hopper"}));
  b->add_option("--prefetch", bench->prefetch,
                "software prefetching in the pair loop: auto (on when the loop's arrays exceed "
                "32 MiB), on or off; results are bitwise the same (default auto)")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  b->add_option("--adapt-threads", bench->adapt_threads,
                "with --threads > 1, run steps on one thread while that is faster (another "
                "process holding a core); results are bitwise the same (default on)")
      ->check(CLI::IsMember({"on", "off"}));
  b->add_option("--barrier-spin", bench->options.barrier_spin,
                "with --threads > 1, how long a thread waiting at one of a step's barriers spins "
                "before it sleeps [s]; results are bitwise the same (default 5e-5)");
  b->add_option("--time-step", bench->options.time_step, "time step [s] (default 2e-6)");
  b->add_option("--cohesion", bench->options.cohesion,
                "cohesion energy density k [J/m^3] (default 1e5)");
  b->add_option("--skin", bench->options.skin,
                "Verlet skin [m] (default 2.5e-4 = d/4, as the scenes' automatic skin)");
  b->add_option(
      "--liggghts-data", bench->liggghts_data,
      "also write the scene's initial state as a LIGGGHTS read_data file (and its box and "
      "hopper geometry [m] in the JSON)");
  AddJsonFlag(*b, bench->json, "print the results as a JSON object");
  SetRun(*b, bench, RunBench);
}

}  // namespace silo::cli
