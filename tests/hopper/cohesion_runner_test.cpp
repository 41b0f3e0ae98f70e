// The DEM side of the cohesion calibration on real (small) runs: replicates with distinct fill
// seeds, their averaging, the bulk discharge rate, and the cache.
#include "silo/hopper/cohesion_runner.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {
namespace {

// Completed runs in the cache (the packings/ folder beside them is not a run).
long CachedRuns(const std::filesystem::path& cache) {
  long n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(cache))
    n += std::filesystem::exists(entry.path() / "summary.json") ? 1 : 0;
  return n;
}

TEST(CohesionRunner, ReplicatesUseDistinctSeedsAndAverage) {
  HopperScene scene =
      ReadScene(std::string(SILO_SOURCE_DIR) + "/studies/scenes/small_free_flowing.toml");
  scene.fill.count = 600;  // a short discharge: ~2 s of wall time per run here
  const auto cache = std::filesystem::temp_directory_path() / "silo_cohesion_runner_test";
  std::filesystem::remove_all(cache);
  CohesionRunnerOptions options;
  options.cache_dir = cache.string();
  options.replicates = 2;
  options.fit_tomas = false;
  const calibration::CohesionRunner runner = MakeDemCohesionRunner(scene, options);
  const calibration::CohesionRunResult r = runner(2e4);
  EXPECT_EQ(r.replicates, 2);
  EXPECT_EQ(r.arched_replicates, 0);
  // Two seeds, two different packings: the bulk rate differs between them, so its standard error
  // is positive but small against the rate (a few per cent between seeds, measured ~1-4 %).
  EXPECT_GT(r.mass_flow_bulk, 0.0);
  EXPECT_GT(r.mass_flow_bulk_stderr, 0.0);
  EXPECT_LT(r.mass_flow_bulk_stderr, 0.15 * r.mass_flow_bulk);
  EXPECT_EQ(CachedRuns(cache), 2);
  // The same k again comes from the cache, identical and without new runs.
  const calibration::CohesionRunResult again = runner(2e4);
  EXPECT_EQ(again.mass_flow_bulk, r.mass_flow_bulk);
  EXPECT_EQ(again.mass_flow_bulk_stderr, r.mass_flow_bulk_stderr);
  EXPECT_EQ(CachedRuns(cache), 2);
  EXPECT_THROW(MakeDemCohesionRunner(scene, CohesionRunnerOptions{.replicates = 0}),
               InvalidParameters);
}

}  // namespace
}  // namespace silo::hopper
