// silo dem run: one hopper discharge from a scene file (hopper/ library).
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <limits>
#include <memory>

#include "commands.hpp"
#include "common_options.hpp"
#include "run_summary_text.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/hopper_builder.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/liggghts_engine.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::cli {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void RequestStop(int) { g_stop.store(true); }

struct DemRunOptions {
  std::string scene;
  hopper::RunOptions run;
  bool quiet = false;
  bool check = false;
  std::string engine = "silo";  // silo | liggghts
  hopper::LiggghtsRunOptions liggghts;
};

// --check: read and build (fill included), report the estimated cost, run nothing.
void Check(const DemRunOptions& o, const hopper::HopperScene& scene) {
  hopper::BuildLimits limits;
  if (o.run.force) limits.max_particle_steps = std::numeric_limits<double>::infinity();
  const hopper::HopperModel model = hopper::BuildHopper(scene, o.run.threads, "", limits);
  std::cout << fmt::format(
      "{}: ok: {} particles, dt = {:.4g} s, estimated {:.3g} particle-steps\n", scene.name,
      model.simulation->particles().size(), model.simulation->options().time_step,
      hopper::EstimateParticleSteps(scene, model.simulation->particles().size(),
                                    model.simulation->options().time_step, model.insertion_top));
}

void Run(const DemRunOptions& o) {
  const hopper::HopperScene scene = hopper::ReadScene(o.scene);
  if (o.check) return Check(o, scene);
  hopper::RunOptions run = o.run;
  run.progress = !o.quiet;
  run.stop_requested = &g_stop;
  std::signal(SIGINT, RequestStop);
  std::signal(SIGTERM, RequestStop);
  hopper::RunSummary s;
  if (o.engine == "liggghts") {  // export, run, import (hopper/liggghts_engine.hpp)
    hopper::LiggghtsRunOptions lig = o.liggghts;
    lig.out_dir = run.out_dir;
    lig.quiet = o.quiet;
    lig.deck.threads = run.threads;
    if (run.resume)
      throw Error(
          "--resume: not available with --engine liggghts (rerun the deck's run.sh instead)");
    s = hopper::RunLiggghtsEngine(scene, lig);
  } else {
    s = hopper::RunHopper(scene, run);
  }
  std::cout << fmt::format("{}: {} ({})\n", scene.name, s.completed ? "completed" : "stopped",
                           s.end_reason);
  PrintFlowSummary(s);
  std::cout << fmt::format("  {} particles, {} steps, {:.1f} s wall, {:.3g} particle-steps/s\n",
                           s.particles, s.steps, s.wall_time_s, s.particle_steps_per_second);
  if (s.one_thread_steps > 0)
    std::cout << fmt::format(
        "  thread adapter: {} steps on one thread, {} switches of the count (its probes "
        "included; docs/dem.md)\n",
        s.one_thread_steps, s.thread_switches);
  if (s.packing_reused)
    std::cout << "  the settled packing came from the cache (an identical fill ran before): its "
                 "settling steps are counted in the steps, not in the wall time or the "
                 "particle-steps\n";
  if (scene.geometry.IsSlot())
    std::cout << fmt::format("  mass flow per depth {:.4g} kg/(m s) (slot depth {:.4g} m)\n",
                             s.mass_flow_steady / scene.geometry.depth, scene.geometry.depth);
  std::cout << fmt::format("  outputs in {}/ (timeseries.csv, {}, summary.json, ...)\n",
                           run.out_dir,
                           scene.geometry.IsSlot() ? "slot_profile.csv" : "radial_profile.csv");
}

}  // namespace

void RegisterDemRunCommand(CLI::App& dem) {
  auto o = std::make_shared<DemRunOptions>();
  CLI::App* cmd = dem.add_subcommand(
      "run",
      "Run a hopper discharge scene (fill, settle, open, discharge) and write its measurements:\n"
      "timeseries.csv, radial_profile.csv (slot_profile.csv for a slot), fields_t*.csv, VTK files "
      "and\n"
      "summary.json in --out.");
  cmd->add_option("scene", o->scene,
                  "scene file (TOML), e.g. studies/scenes/small_free_flowing.toml")
      ->required()
      ->check(CLI::ExistingFile);
  AddOutOption(*cmd, o->run.out_dir, "output folder (default out/run)");
  AddThreadsOption(*cmd, o->run.threads, "OpenMP threads (default 1)");
  cmd->add_flag("--resume", o->run.resume, "continue from the last checkpoint in --out");
  AddQuietFlag(*cmd, o->quiet);
  cmd->add_flag(
      "--check", o->check,
      "read the scene and build the filled hopper, print the estimated cost, run nothing");
  cmd->add_flag(
      "--force", o->run.force,
      "run even if the estimated cost exceeds 1e13 particle-steps (about a month on one core)");
  cmd->add_option("--engine", o->engine,
                  "silo (default) or liggghts: export the scene as a LIGGGHTS deck into "
                  "OUT/liggghts, run it, import it "
                  "(docs/liggghts.md)")
      ->check(CLI::IsMember({"silo", "liggghts"}));
  cmd->add_option("--processes", o->liggghts.processes,
                  "MPI processes of --engine liggghts (mpirun -np N)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--facets", o->liggghts.deck.facets,
                  "--engine liggghts: sectors of the cone/cylinder meshes");
  cmd->add_option("--allow-missing", o->liggghts.deck.allow_missing,
                  "--engine liggghts: scene features that may be dropped (drag)")
      ->delimiter(',');
  cmd->add_option("--mpirun-flags", o->liggghts.mpirun_flags,
                  "--engine liggghts: extra mpirun flags (e.g. --oversubscribe)");
  SetRun(*cmd, o, Run);
}

}  // namespace silo::cli
