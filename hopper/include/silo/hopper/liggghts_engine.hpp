// LIGGGHTS as a second engine of `silo dem run` and of studies: export the scene's deck
// (liggghts_export.hpp), run it with run.sh (mpirun -np N liggghts -in in.silo), import the dumps
// into silo's outputs (liggghts_import.hpp), in one call.
//
// Contract. RunLiggghtsEngine writes the deck into options.deck_dir (default out_dir/liggghts),
// runs it there and writes timeseries.csv, the profile, fields, VTK and summary.json (engine =
// "liggghts") into out_dir. Missing tools are an Error naming the Debian package to install
// (`liggghts`; `openmpi-bin` for mpirun when processes > 1). A failed LIGGGHTS run is an Error
// with the deck folder and the last lines of its screen output.
#pragma once

#include <string>

#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/liggghts_export.hpp"

namespace silo::hopper {

struct LiggghtsRunOptions {
  std::string out_dir = "out/run";
  std::string deck_dir;      ///< "" = out_dir/liggghts
  int processes = 1;         ///< MPI processes (mpirun -np N when N > 1)
  std::string mpirun_flags;  ///< extra mpirun flags (e.g. --oversubscribe); $MPIRUN_FLAGS otherwise
  LiggghtsExportOptions deck;  ///< facets, allow_missing, ...
  bool quiet = false;          ///< no progress lines on stderr
};

/// Path of `program` on $PATH, or "" if absent.
std::string FindOnPath(const std::string& program);

/// Throws silo::Error naming the Debian package when liggghts (or, for processes > 1, mpirun)
/// is not on $PATH ($LIGGGHTS overrides the liggghts binary).
void RequireLiggghts(int processes);

RunSummary RunLiggghtsEngine(const HopperScene& scene, const LiggghtsRunOptions& options);

}  // namespace silo::hopper
