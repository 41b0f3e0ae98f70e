// silo dem shear-test: the virtual Jenike shear tester (hopper/shear_cell.hpp). Runs the shear-cell
// scene and writes, in --out: shear_test.toml (the format `silo jenike` reads), curves/<test>.csv
// (shear stress against displacement), summary.json. Then evaluates the file with the Jenike chain
// (yield loci, sigma_c, flow function) and prints it; `silo jenike` gives ff and b_min.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>

#include "commands.hpp"
#include "common_options.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/shear_cell.hpp"
#include "silo/hopper/shear_cell_io.hpp"
#include "silo/tomas/shear_test.hpp"
#include "silo/tomas/shear_test_evaluation.hpp"

namespace silo::cli {
namespace {

struct ShearTestOptions {
  std::string scene;
  std::string out = "out/shear_test";
  int threads = 1;
  double cohesion = -1;    // < 0: the scene's
  std::uint64_t seed = 0;  // 0: the scene's
  bool quiet = false;
};

void Run(const ShearTestOptions& o) {
  hopper::ShearCellScene scene = hopper::ReadShearCellScene(o.scene);
  if (o.cohesion >= 0) hopper::SetShearCellCohesion(scene, o.cohesion);
  if (o.seed > 0) scene.cell.seed = o.seed;
  hopper::ShearRunOptions ro;
  ro.threads = o.threads;
  if (!o.quiet)
    ro.progress = [](const std::string& line) { std::cerr << "shear-test: " << line << "\n"; };
  const hopper::ShearTestResult r = hopper::RunShearTests(scene, ro);
  std::filesystem::create_directories(o.out);
  const std::string file = (std::filesystem::path(o.out) / "shear_test.toml").string();
  hopper::WriteShearTestFile(r, file);
  hopper::WriteShearCurves(r, (std::filesystem::path(o.out) / "curves").string());
  WriteFileAtomically((std::filesystem::path(o.out) / "summary.json").string(),
                      hopper::ShearSummaryJson(scene, r));

  constexpr double kDeg = 180.0 / std::numbers::pi;
  std::cout << fmt::format(
      "shear test of {} (k = {:.4g} J/m^3): {} particles, {:.4g} particle-steps, {:.1f} s, "
      "largest I = {:.3g}\n",
      scene.name, scene.particle_particle.cohesion_energy_density, r.bulk_particles,
      r.particle_steps, r.wall_seconds, r.max_inertial_number);
  for (std::size_t i = 0; i < r.levels.size(); ++i) {
    const auto& l = r.levels[i];
    std::cout << fmt::format(
        "  level {}: pre-shear sigma {:.4g} Pa tau {:.4g} Pa (tau/sigma {}, drift {:.1f} %), "
        "rho_b {:.4g} kg/m^3\n",
        i + 1, l.pre_shear.sigma, l.pre_shear.tau,
        l.pre_shear.sigma > 0 ? fmt::format("{:.3f}", l.pre_shear.tau / l.pre_shear.sigma)
                              : std::string("-"),  // the load was lost: no ratio
        100 * l.pre_shear.steady_drift, l.pre_shear.bulk_density);
    for (const auto& q : l.shear)
      std::cout << fmt::format(
          "    shear to failure at {:.4g} Pa: peak tau {:.4g} Pa at strain {:.3f}{}\n", q.sigma,
          q.tau, q.peak_strain, q.peak_inside ? "" : " (still rising)");
  }
  for (const auto& w : r.wall)
    std::cout << fmt::format("  wall: sigma_w {:.4g} Pa tau_w {:.4g} Pa (phi_x {:.2f} deg)\n",
                             w.sigma, w.tau, std::atan2(w.tau, w.sigma) * kDeg);
  for (const auto& w : r.warnings) std::cout << "  warning: " << w << "\n";
  // The Jenike chain on the file just written: the check that `silo jenike` accepts it.
  try {
    const auto test = tomas::jenike::ReadShearTestFile(file);
    const auto ev = tomas::jenike::EvaluateShearTest(test);
    for (std::size_t i = 0; i < ev.levels.size(); ++i) {
      const auto& c = ev.levels[i].circles;
      std::cout << fmt::format(
          "  Jenike level {}: phi_lin {:.2f} deg, tau_c {:.4g} Pa, sigma_1 {:.4g} Pa, sigma_c "
          "{:.4g} Pa, phi_e {:.2f} deg\n",
          i + 1, c.phi_lin * kDeg, c.tau_c, c.sigma_1, c.sigma_c, c.phi_e * kDeg);
    }
  } catch (const Error& e) {
    std::cout << "  the Jenike chain rejects the measured points: " << e.what() << "\n";
  }
  std::cout << fmt::format(
      "  wrote {} (run `silo jenike {}` for ff and b_min), curves/, summary.json\n", file, file);
}

}  // namespace

void RegisterDemShearTestCommand(CLI::App& dem) {
  auto o = std::make_shared<ShearTestOptions>();
  CLI::App* cmd = dem.add_subcommand("shear-test",
                                     "Virtual Jenike shear test of a hopper scene's material "
                                     "(docs/shear_test.md): pre-shear and shear to\n"
                                     "failure per consolidation level, wall test; writes "
                                     "shear_test.toml (for `silo jenike`), curves/*.csv and\n"
                                     "summary.json in --out.");
  cmd->add_option("scene", o->scene,
                  "shear-cell scene (TOML, [test] kind = \"shear_cell\"), e.g. "
                  "studies/scenes/shear_small_cohesive.toml")
      ->required()
      ->check(CLI::ExistingFile);
  AddOutOption(*cmd, o->out, "output folder (default out/shear_test)");
  AddThreadsOption(*cmd, o->threads, "OpenMP threads (default 1)");
  cmd->add_option("--cohesion", o->cohesion,
                  "override the particle cohesion energy density k [J/m^3] (the wall's too where "
                  "it equals it)")
      ->check(CLI::Range(0.0, 1e12));
  cmd->add_option("--seed", o->seed, "override the cell's seed (>= 1)")
      ->check(CLI::Range(1, 1 << 30));
  AddQuietFlag(*cmd, o->quiet);
  SetRun(*cmd, o, Run);
}

}  // namespace silo::cli
