// Both engines on the same scene files (issue 13), end to end: silo's DEM and LIGGGHTS 3.8
// through `RunLiggghtsEngine` (export, run.sh, import). Needs the Debian packages liggghts and
// openmpi-bin: without them these tests FAIL (CI installs them; scripts/setup does), they never
// skip.
//
//  - small_free_flowing.toml, fill seeds 1 and 2, on both engines: the seed-averaged steady mass
//    flows agree within 5 %, and every run lies inside the Beverloo band of
//    tests/hopper/hopper_run_test.cpp;
//  - seed 1 on LIGGGHTS with 1 and 2 MPI processes: statistically the same steady flow (the
//    difference within 3 combined standard errors of the stationary-window means);
//  - small_cohesive.toml arches on both.
// Cost: 123 s in all on the shared 2-core development machine (numbers in docs/liggghts.md).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/liggghts_engine.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/tomas/beverloo.hpp"

namespace silo::hopper {
namespace {

namespace fs = std::filesystem;
const std::string kScenes = std::string(SILO_SOURCE_DIR) + "/studies/scenes/";

std::string Root(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("silo_liggghts_e2e_" + name);
  fs::remove_all(p);
  return p.string();
}

RunSummary RunSilo(const HopperScene& scene, const std::string& dir) {
  RunOptions o;
  o.out_dir = dir;
  o.progress = false;
  return RunHopper(scene, o);
}

RunSummary RunLiggghts(const HopperScene& scene, const std::string& dir, int processes) {
  LiggghtsRunOptions o;
  o.out_dir = dir;
  o.processes = processes;
  // Yield when idle: on a machine shared with other ctest jobs, busy-polling ranks lose whole
  // scheduler slices (measured: 160 s against 47 s for the 2-process run here).
  o.mpirun_flags = "--oversubscribe --mca mpi_yield_when_idle 1";
  o.quiet = true;
  return RunLiggghtsEngine(scene, o);
}

// Mean and standard error of the mass flow over the stationary window of a run folder, from
// blocks of 5 samples (neighbouring samples of a granular flow are correlated).
std::pair<double, double> WindowMeanAndError(const std::string& dir) {
  const auto j = nlohmann::json::parse(ReadFile(dir + "/summary.json"));
  const double t0 = j["stationary_window"]["t_start"].get<double>(),
               t1 = j["stationary_window"]["t_end"].get<double>();
  const CsvTable ts = CsvTable::Read(dir + "/timeseries.csv");
  std::vector<double> blocks, block;
  for (const auto& row : ts.rows) {
    if (row[0] < t0 - 1e-12 || row[0] > t1 + 1e-12) continue;
    block.push_back(row[2]);
    if (block.size() == 5) {
      double s = 0;
      for (double v : block) s += v;
      blocks.push_back(s / 5);
      block.clear();
    }
  }
  double mean = 0, var = 0;
  for (double b : blocks) mean += b;
  mean /= double(blocks.size());
  for (double b : blocks) var += (b - mean) * (b - mean);
  var /= double(blocks.size() - 1);
  return {mean, std::sqrt(var / double(blocks.size()))};
}

std::pair<double, double> BeverlooBand(
    const HopperScene& scene) {  // as tests/hopper/hopper_run_test.cpp
  tomas::BeverlooParameters low;
  low.outlet_diameter = scene.geometry.outlet_diameter;
  low.particle_diameter = scene.particles.diameter_min;
  low.bulk_density = 0.6 * scene.materials[0].density;
  low.discharge_coefficient = 0.55;
  low.shape_coefficient = 1.5;
  tomas::BeverlooParameters high = low;
  high.discharge_coefficient = 0.65;
  high.shape_coefficient = 1.4;
  high.hopper_half_angle = scene.geometry.half_angle;
  return {tomas::BeverlooMassFlow(low), tomas::BeverlooMassFlow(high)};
}

TEST(LiggghtsEngine, ToolsAreInstalled) {
  // A missing package is a failure, not a skip: CI installs liggghts and openmpi-bin.
  EXPECT_NO_THROW(RequireLiggghts(2));
}

TEST(LiggghtsEngine, FreeFlowingSameFlowOnBothEnginesAndProcessCounts) {
  const std::string root = Root("free");
  const HopperScene base = ReadScene(kScenes + "small_free_flowing.toml");
  const auto [low, high] = BeverlooBand(base);
  double silo_sum = 0, lig_sum = 0;
  nlohmann::json record;
  for (std::uint64_t seed : {1u, 2u}) {
    HopperScene scene = base;
    scene.fill.seed = seed;
    const RunSummary s = RunSilo(scene, fmt::format("{}/silo_seed{}", root, seed));
    const RunSummary l = RunLiggghts(scene, fmt::format("{}/liggghts_seed{}", root, seed), 1);
    for (const RunSummary* r : {&s, &l}) {
      ASSERT_TRUE(r->stationary_found) << r->end_reason;
      EXPECT_FALSE(r->arched);
      EXPECT_GT(r->mass_flow_steady, low) << "seed " << seed << (r == &s ? " silo" : " liggghts");
      EXPECT_LT(r->mass_flow_steady, high) << "seed " << seed << (r == &s ? " silo" : " liggghts");
    }
    silo_sum += s.mass_flow_steady;
    lig_sum += l.mass_flow_steady;
    record[fmt::format("seed{}", seed)] = {{"silo_mass_flow", s.mass_flow_steady},
                                           {"silo_wall_s", s.wall_time_s},
                                           {"liggghts_mass_flow", l.mass_flow_steady},
                                           {"liggghts_wall_s", l.wall_time_s}};
  }
  EXPECT_NEAR(lig_sum / silo_sum, 1.0, 0.05)
      << "seed-averaged steady mass flow: silo " << silo_sum / 2 << " kg/s, LIGGGHTS "
      << lig_sum / 2 << " kg/s";

  // One and two MPI processes on seed 1: statistically the same flow.
  HopperScene scene = base;
  scene.fill.seed = 1;
  const RunSummary two = RunLiggghts(scene, root + "/liggghts_seed1_np2", 2);
  ASSERT_TRUE(two.stationary_found) << two.end_reason;
  const auto [m1, e1] = WindowMeanAndError(root + "/liggghts_seed1");
  const auto [m2, e2] = WindowMeanAndError(root + "/liggghts_seed1_np2");
  EXPECT_LT(std::abs(m1 - m2), 3.0 * std::hypot(e1, e2))
      << "1 process " << m1 << " +- " << e1 << " kg/s, 2 processes " << m2 << " +- " << e2
      << " kg/s";
  record["seed1_np2"] = {{"liggghts_mass_flow", two.mass_flow_steady},
                         {"liggghts_wall_s", two.wall_time_s},
                         {"window_mean_np1", m1},
                         {"window_error_np1", e1},
                         {"window_mean_np2", m2},
                         {"window_error_np2", e2}};
  record["beverloo_band"] = {low, high};
  WriteFileAtomically(root + "/comparison.json", record.dump(2) + "\n");
  std::cout << record.dump(2) << "\n";
}

TEST(LiggghtsEngine, CohesiveSceneArchesOnBoth) {
  const std::string root = Root("cohesive");
  const HopperScene scene = ReadScene(kScenes + "small_cohesive.toml");
  const RunSummary s = RunSilo(scene, root + "/silo");
  const RunSummary l = RunLiggghts(scene, root + "/liggghts", 1);
  EXPECT_TRUE(s.arched) << "silo: " << s.end_reason;
  EXPECT_TRUE(l.arched) << "liggghts: " << l.end_reason;
  std::cout << fmt::format(
      "silo: {} (discharged {:.4g} kg, {:.1f} s); liggghts: {} (discharged {:.4g} kg, {:.1f} s)\n",
      s.end_reason, s.discharged_mass, s.wall_time_s, l.end_reason, l.discharged_mass,
      l.wall_time_s);
}

}  // namespace
}  // namespace silo::hopper
