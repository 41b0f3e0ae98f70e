#include "silo/hopper/run_cache.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "silo/core/atomic_file.hpp"
#include "silo/core/checkpoint_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/liggghts_engine.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {

namespace {
std::string KeyedDescription(const HopperScene& scene) {
  HopperScene keyed = scene;
  keyed.source.clear();  // where the scene came from does not change the run
  return DescribeScene(keyed);
}
}  // namespace

std::string RunDirOf(const HopperScene& scene, const std::string& runs_dir,
                     const RunEngine& engine) {
  // The tag changes whenever the solver or the measurements change, so that no run from an older
  // build is reused (v2: stationary window = longest in-band stretch). A LIGGGHTS run is keyed
  // apart (the process count is not in the key: it does not change the flow statistically).
  std::string tag =
      engine.name == "silo" ? "silo run v2\n" : "silo run v2 engine " + engine.name + "\n";
  for (const auto& m : engine.allow_missing) tag += "without " + m + "\n";
  return runs_dir + "/" + fmt::format("{:016x}", Fnv1a64(tag + KeyedDescription(scene)));
}

CachedRun RunOrReuse(const HopperScene& scene, const std::string& runs_dir, int threads,
                     bool progress, const RunEngine& engine) {
  const std::string description = KeyedDescription(scene);
  CachedRun out;
  out.dir = RunDirOf(scene, runs_dir, engine);
  if (std::filesystem::exists(out.dir + "/summary.json")) {
    out.reused = true;
    return out;
  }
  RunOptions run;
  run.out_dir = out.dir;
  run.threads = threads;
  run.progress = progress;
  run.resume = std::filesystem::exists(out.dir + "/checkpoint.bin");
  std::filesystem::create_directories(out.dir);
  WriteFileAtomically(out.dir + "/scene_echo.toml", description);
  RunSummary summary;
  if (engine.name == "liggghts") {
    LiggghtsRunOptions lig;
    lig.out_dir = out.dir;
    lig.processes = engine.processes;
    lig.quiet = !progress;
    lig.deck.threads = threads;
    lig.deck.allow_missing = engine.allow_missing;
    summary = RunLiggghtsEngine(scene, lig);
  } else {
    summary = RunHopper(scene, run);
  }
  if (!summary.completed)
    throw Error(
        fmt::format("run {} ({}) did not complete: {}", out.dir, scene.name, summary.end_reason));
  return out;
}

}  // namespace silo::hopper
