// Several DEM runs at once: independent runs (the cases of a study, the points of one round of an
// outlet reduction) go to `jobs` workers, each run on `threads` OpenMP threads. On a machine with
// few cores, jobs x 1 thread scales better than 1 job x jobs threads: runs share no data, so
// there is no barrier per step and no reduction of force buffers (docs/dem.md, threading).
#pragma once

#include <semaphore>
#include <string>
#include <vector>

#include "silo/hopper/run_cache.hpp"
#include "silo/hopper/scene.hpp"

namespace silo::hopper {

/// Slots shared by pools that run at the same time (a study's discharges and its outlet
/// reduction): together they never run more than `count` DEM runs at once.
class RunSlots {
 public:
  explicit RunSlots(int count) : semaphore_(count) {}
  void Acquire() { semaphore_.acquire(); }
  void Release() { semaphore_.release(); }

 private:
  std::counting_semaphore<64> semaphore_;
};

struct RunPoolOptions {
  std::string runs_dir;       ///< cache folder of the runs (run_cache.hpp)
  int jobs = 1;               ///< runs at once (>= 1)
  int threads = 1;            ///< OpenMP threads per run (>= 1)
  bool progress = false;      ///< per-run progress (only with jobs = 1); else one line per run
  RunSlots* slots = nullptr;  ///< shared with other pools: each run holds one while it runs
  RunEngine engine;           ///< silo (default) or liggghts (run_cache.hpp)
};

/// Runs (or reuses) every scene, in parallel; results in the order of `scenes`. If a run throws,
/// the others finish and the first error (in scene order) is rethrown.
std::vector<CachedRun> RunOrReuseAll(const std::vector<HopperScene>& scenes,
                                     const RunPoolOptions& options);

}  // namespace silo::hopper
