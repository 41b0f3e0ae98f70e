// Registration of the `silo` subcommands. Each subcommand lives in its own file
// (`<name>_command.cpp`) and adds itself to the CLI11 app; its callback throws silo::Error on
// failure, and main() turns that into a message and an exit status.
#pragma once

#include <CLI/CLI.hpp>

namespace silo::cli {

void RegisterTomasCommand(CLI::App& app);         // silo tomas
void RegisterJenikeCommand(CLI::App& app);        // silo jenike   (tomas/ Jenike chain)
void RegisterDemCommand(CLI::App& app);           // silo dem ...  (dem/)
void RegisterCalibrateCommand(CLI::App& app);     // silo calibrate tomas (calibration/)
void RegisterDemRunCommand(CLI::App& dem);        // silo dem run (hopper/), under `silo dem`
void RegisterDemShearTestCommand(CLI::App& dem);  // silo dem shear-test (hopper/shear_cell)
void RegisterDemLiggghtsCommands(
    CLI::App& dem);  // silo dem export|import liggghts (hopper/liggghts_*)
void RegisterCalibrateCohesionCommand(
    CLI::App& calibrate);                   // silo calibrate cohesion (needs the DEM)
void RegisterReportCommand(CLI::App& app);  // silo report (reports/; reads hopper runs)

void RegisterStudyCommand(CLI::App& app);  // silo study (hopper/ studies)

}  // namespace silo::cli
