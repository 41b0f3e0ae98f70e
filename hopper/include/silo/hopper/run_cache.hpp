// DEM runs cached by the content of their inputs: a run of a scene lives in
// <runs_dir>/<16-hex hash of the full scene description>/. A folder with summary.json is a
// finished run and is reused; one with only checkpoint.bin is resumed; otherwise the run starts.
#pragma once

#include <string>
#include <vector>

#include "silo/hopper/scene.hpp"

namespace silo::hopper {

/// Which engine runs a scene: silo's DEM, or LIGGGHTS through liggghts_engine.hpp (export, run,
/// import) with `processes` MPI processes. A LIGGGHTS run has its own cache folder.
struct RunEngine {
  std::string name = "silo";               ///< "silo" | "liggghts"
  int processes = 1;                       ///< MPI processes (liggghts)
  std::vector<std::string> allow_missing;  ///< liggghts: features that may be dropped ("drag")
};

struct CachedRun {
  std::string dir;      ///< the run's folder
  bool reused = false;  ///< true: summary.json existed, nothing was run
};

/// The folder a run of `scene` lives in (a hash of its full description).
std::string RunDirOf(const HopperScene& scene, const std::string& runs_dir,
                     const RunEngine& engine = {});

/// Runs `scene` (or reuses or resumes its run). Throws silo::Error if the run did not complete.
CachedRun RunOrReuse(const HopperScene& scene, const std::string& runs_dir, int threads,
                     bool progress, const RunEngine& engine = {});

}  // namespace silo::hopper
