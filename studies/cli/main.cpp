// The `silo` command line: one program, one subcommand per capability.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "silo/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "silo - discharge of cohesive bulk solids from hoppers.\n"
      "TOMAS outflow model, Jenike minimum outlet, DEM hopper discharge and calibration.\n"
      "All quantities are SI (m, s, kg, Pa) unless an option says otherwise."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "silo 0.1.0");
  silo::cli::RegisterTomasCommand(app);
  silo::cli::RegisterCalibrateCommand(app);
  silo::cli::RegisterJenikeCommand(app);
#ifdef SILO_HAVE_DEM
  silo::cli::RegisterDemCommand(app);
  silo::cli::RegisterDemRunCommand(*app.get_subcommand("dem"));
  silo::cli::RegisterDemShearTestCommand(*app.get_subcommand("dem"));
  silo::cli::RegisterDemLiggghtsCommands(*app.get_subcommand("dem"));
  silo::cli::RegisterCalibrateCohesionCommand(*app.get_subcommand("calibrate"));
  silo::cli::RegisterReportCommand(app);
  silo::cli::RegisterStudyCommand(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const silo::InputError& e) {
    std::fprintf(stderr, "silo: input error: %s\n", e.what());
    return 2;
  } catch (const silo::InvalidParameters& e) {
    std::fprintf(stderr, "silo: invalid parameters: %s\n", e.what());
    return 2;
  } catch (const silo::Interrupted& e) {
    std::fprintf(stderr, "silo: %s\n", e.what());
    return 130;
  } catch (const silo::Error& e) {
    std::fprintf(stderr, "silo: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "silo: unexpected error: %s\n", e.what());
    return 1;
  }
  return 0;
}
