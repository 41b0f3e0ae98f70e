// silo dem export liggghts / silo dem import liggghts: LIGGGHTS 3.8 as a second engine behind the
// same scene file and the same outputs (hopper/liggghts_export.hpp, liggghts_import.hpp).
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common_options.hpp"
#include "run_summary_text.hpp"
#include "silo/hopper/liggghts_export.hpp"
#include "silo/hopper/liggghts_import.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::cli {
namespace {

struct ExportFlags {
  std::string scene;
  std::string out;
  hopper::LiggghtsExportOptions options;
};

void RunExport(const ExportFlags& f) {
  const hopper::HopperScene scene = hopper::ReadScene(f.scene);
  const hopper::LiggghtsDeck deck = hopper::ExportLiggghtsDeck(scene, f.options);
  hopper::WriteLiggghtsDeck(deck, f.out);
  std::cout << fmt::format("{}: LIGGGHTS deck in {}/ ({} particles, dt = {:.4g} s, {} files)\n",
                           scene.name, f.out, deck.particles, deck.time_step, deck.files.size());
  for (const auto& m : deck.missing) std::cout << "  not represented (allowed): " << m << "\n";
  std::cout << fmt::format("  run:    {}/run.sh N      (mpirun -np N liggghts -in in.silo)\n",
                           f.out);
  std::cout << fmt::format("  import: silo dem import liggghts {} --out RUN\n", f.out);
}

struct ImportFlags {
  std::string dir;
  std::string out;
};

void RunImport(const ImportFlags& f) {
  const hopper::RunSummary s = hopper::ImportLiggghtsRun(f.dir, f.out);
  std::cout << fmt::format("liggghts run {}: {}\n", f.dir, s.end_reason);
  PrintFlowSummary(s);
  std::cout << fmt::format("  {} particles, {} steps, {:.1f} s wall (LIGGGHTS)\n", s.particles,
                           s.steps, s.wall_time_s);
  std::cout << fmt::format(
      "  outputs in {}/ (timeseries.csv, summary.json with engine = \"liggghts\", ...)\n", f.out);
}

}  // namespace

void RegisterDemLiggghtsCommands(CLI::App& dem) {
  auto ex = std::make_shared<ExportFlags>();
  CLI::App* e = dem.add_subcommand("export", "Write a scene as the input of another DEM engine.");
  e->require_subcommand(1);
  CLI::App* el = e->add_subcommand(
      "liggghts",
      "A complete, commented LIGGGHTS 3.8 deck for a scene (in.silo, run.sh, particles.data with "
      "silo's fill,\n"
      "STL walls, scene.toml, silo_deck.json). Run it with DIR/run.sh N (mpirun -np N liggghts -in "
      "in.silo),\n"
      "read it back with silo dem import liggghts DIR --out RUN. See docs/liggghts.md.");
  el->add_option("scene", ex->scene, "scene file (TOML)")->required()->check(CLI::ExistingFile);
  AddOutOption(*el, ex->out, "deck folder")->required();
  el->add_option("--allow-missing", ex->options.allow_missing,
                 "scene features LIGGGHTS cannot represent that may be dropped (recorded in the "
                 "deck's header): drag")
      ->delimiter(',');
  el->add_option("--facets", ex->options.facets,
                 fmt::format("sectors of the cone/cylinder meshes around the axis (default {})",
                             hopper::kDefaultLiggghtsFacets));
  el->add_option("--rings", ex->options.rings,
                 "rings of the cone/cylinder meshes along the slant (0: triangles about as tall as "
                 "wide; default 1)");
  el->add_option("--contact-area", ex->options.contact_area,
                 "fix wall/gran contact_area value: overlap, projection or 'constant A' (LIGGGHTS "
                 "3.8: heat conduction only)");
  el->add_option("--curvature", ex->options.curvature_deg,
                 "fix mesh/surface curvature [deg]: facets meeting at a smaller angle form one "
                 "surface (0: LIGGGHTS' default)");
  el->add_option("--processes", ex->options.processes,
                 "default MPI process count written into run.sh")
      ->check(CLI::PositiveNumber);
  AddThreadsOption(*el, ex->options.threads, "threads for silo's fill");
  SetRun(*el, ex, RunExport);

  auto im = std::make_shared<ImportFlags>();
  CLI::App* i = dem.add_subcommand("import", "Read another DEM engine's run into silo's outputs.");
  i->require_subcommand(1);
  CLI::App* il = i->add_subcommand("liggghts",
                                   "Read the dumps of a LIGGGHTS run of an exported deck and write "
                                   "timeseries.csv, radial_profile.csv (or\n"
                                   "slot_profile.csv), fields_t*.csv, VTK files and summary.json "
                                   "(engine = \"liggghts\") into --out.");
  il->add_option("dir", im->dir, "deck folder after run.sh")
      ->required()
      ->check(CLI::ExistingDirectory);
  AddOutOption(*il, im->out, "run folder")->required();
  SetRun(*il, im, RunImport);
}

}  // namespace silo::cli
