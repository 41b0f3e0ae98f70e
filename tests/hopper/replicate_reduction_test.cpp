// The outlet reduction with replicate fills (outlet_reduction.hpp, issue 33) against a model
// hopper whose arching probability is known (no DEM): each "run" draws its outcome from a
// logistic P(arch | ln b') with a hash of its outlet and fill seed, and writes a run folder that
// does that (synthetic_run.hpp), which the reduction reads back as it reads a DEM run.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

#include "silo/core/checkpoint_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/arching_calibration.hpp"
#include "silo/hopper/outlet_reduction.hpp"
#include "silo/hopper/scene_io.hpp"
#include "synthetic_run.hpp"
#include "test_paths.hpp"

namespace silo::hopper {
namespace {

using testing::SyntheticRun;

// A uniform in [0, 1) from a key (FNV-1a, then splitmix64's finaliser: FNV alone leaves the high
// bits nearly the same for keys that differ in the last character): the same run always gives
// the same outcome.
double UniformOf(const std::string& key) {
  std::uint64_t z = Fnv1a64(key);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return double(z >> 11) * 0x1.0p-53;
}

struct LogisticHopper {
  double b50 = 0.012, scale = 0.06;  // [m], [-] in ln b'
  std::string root;
  int runs = 0, batches = 0;
  std::map<double, int> runs_at;  // outlet -> runs
  double P(double b) const { return 1.0 / (1.0 + std::exp((std::log(b) - std::log(b50)) / scale)); }
  std::vector<std::string> operator()(const std::vector<HopperScene>& scenes) {
    ++batches;
    std::vector<std::string> dirs;
    for (const HopperScene& s : scenes) {
      const double b = s.geometry.outlet_diameter;
      const std::string key = fmt::format("{:.17g} {}", b, s.fill.seed);
      const double u = UniformOf(key);
      SyntheticRun r;
      r.max_time = s.discharge.max_time;
      r.hold = s.discharge.no_flow_hold;
      if (u < P(b)) r.arch_at = 0.0205;
      const std::string dir = fmt::format("{}/run{}", root, runs++);
      testing::WriteSyntheticRun(dir, r);
      runs_at[b] += 1;
      dirs.push_back(dir);
    }
    return dirs;
  }
};

ReductionCase Case(std::uint64_t seed) {
  HopperScene s = ReadScene(testing::kScenes + "paper_demo.toml");
  s.fill.seed = seed;
  return {"case", s, std::nullopt, "", {}, {}, 0, 0, 0};
}

BminSpec Spec() {
  BminSpec spec;
  spec.lower_fraction = 0.2;
  spec.iterations = 4;
  spec.log_scale = true;
  spec.fill_height_factor = 2.0;
  spec.max_time = 0.15;
  spec.cap = 0.2;
  spec.no_flow_hold = 0.0495;
  spec.seeds = 4;
  spec.max_seeds = 8;
  return spec;
}

LogisticHopper Hopper(const std::string& name) {
  LogisticHopper h;
  h.root = std::filesystem::path(testing::OutDir("replicate_" + name)).parent_path().string();
  return h;
}

// 100 independent reductions (fill seeds 1, 1001, ...) on the model hopper: how often the true
// b50 lies inside the 90 % interval when the outlets are chosen adaptively. Measured: 91 of 100
// with the default bias-reduced (Firth) likelihood; 80 with the plain likelihood, because the
// adaptive design puts its outlets where the verdicts are mixed and with 4-8 seeds per outlet
// the plain fit is then often quasi-separated (s at its bound), which makes the profile interval
// too narrow. (A fixed design of 7 outlets x 6 seeds: 92 and 91,
// tests/calibration/arching_probability_test.cpp.) The bound 84 is the measured rate less two
// binomial standard deviations (sqrt(100 x 0.91 x 0.09) = 2.9): it fails if the coverage drops
// to the plain likelihood's, not by chance. The outcomes are a fixed hash of (outlet, seed): the
// count is the same every time.
TEST(ReplicateReduction, RecoversTheModelsB50InsideItsInterval) {
  int covered = 0, replications = 100;
  std::vector<double> widths;
  for (int rep = 0; rep < replications; ++rep) {
    LogisticHopper hopper = Hopper(fmt::format("cover{}", rep));
    const auto r = ReduceOutletsWithSeeds({Case(1 + 1000 * rep)}, Spec(), 2, std::ref(hopper));
    ASSERT_EQ(r.size(), 1u);
    ASSERT_TRUE(r[0].probability && r[0].probability->fitted) << r[0].note;
    const auto& p = *r[0].probability;
    covered += p.b50_low <= hopper.b50 && hopper.b50 <= p.b50_high ? 1 : 0;
    EXPECT_NEAR(r[0].b_min_over_b, p.b50 / 0.02, 1e-12);
    widths.push_back(p.b50_high / p.b50_low);
    EXPECT_EQ(int(r[0].outcomes.size()), hopper.runs);
  }
  EXPECT_GE(covered, 84) << covered << " of " << replications;
  // the rounds narrowed the interval: from [4, 20] mm (ratio 5) to a median ratio below 1.2
  std::sort(widths.begin(), widths.end());
  EXPECT_LT(widths[widths.size() / 2], 1.2) << widths[widths.size() / 2];
  fmt::print("covered {} of {}; median interval ratio {:.3f}\n", covered, replications,
             widths[widths.size() / 2]);
}

TEST(ReplicateReduction, RunsEveryOutletWithItsSeedsAndAddsSeedsWhereMixed) {
  LogisticHopper hopper = Hopper("seeds");
  const BminSpec spec = Spec();
  const auto r = ReduceOutletsWithSeeds({Case(1)}, spec, 2, std::ref(hopper));
  bool some_extra = false;
  for (const auto& [b, n] : hopper.runs_at) {
    EXPECT_GE(n, spec.seeds) << b;
    EXPECT_LE(n, spec.max_seeds) << b;
    some_extra = some_extra || n > spec.seeds;
  }
  EXPECT_TRUE(some_extra);  // the curve is wide enough for mixed verdicts near b50
  // seeds are the base seed + 0, 1, ... at every outlet
  std::map<double, std::vector<std::uint64_t>> seeds;
  for (const auto& o : r[0].outcomes) seeds[o.outlet].push_back(o.seed);
  for (const auto& [b, list] : seeds)
    for (std::size_t i = 0; i < list.size(); ++i) EXPECT_EQ(list[i], 1 + i) << b;
  int most = 0;
  for (const auto& [b, n] : hopper.runs_at) most = std::max(most, n);
  EXPECT_EQ(r[0].seeds_max, most);
  EXPECT_EQ(r[0].seeds_min, spec.seeds);
  EXPECT_NE(r[0].verdict_rule.find("undecided at 0.2 s"), std::string::npos) << r[0].verdict_rule;
}

TEST(ReplicateReduction, StopsAddingOutletsAtTheBudget) {
  LogisticHopper hopper = Hopper("budget");
  BminSpec spec = Spec();
  spec.max_runs = 12;
  spec.iterations = 10;
  const auto r = ReduceOutletsWithSeeds({Case(1)}, spec, 2, std::ref(hopper));
  // the budget is a hard cap on the rounds' runs (the smallest outlet's seeds come first)
  EXPECT_EQ(hopper.runs, spec.max_runs) << hopper.runs;
}

TEST(ReplicateReduction, FlowAtTheSmallestOutletEndsTheCase) {
  LogisticHopper hopper = Hopper("flows");
  hopper.b50 = 0.001;  // far below the smallest outlet (2.05 d = 2.05 mm; 0.2 b = 4 mm)
  const auto r = ReduceOutletsWithSeeds({Case(1)}, Spec(), 2, std::ref(hopper));
  EXPECT_EQ(hopper.runs, 4);  // the smallest outlet's seeds
  EXPECT_FALSE(r[0].probability->fitted);
  EXPECT_NE(r[0].note.find("no run arched"), std::string::npos) << r[0].note;
  EXPECT_DOUBLE_EQ(r[0].bracket_high, 0.2);
}

TEST(ReplicateReduction, ArchingEverywhereRunsTheFullOutlet) {
  LogisticHopper hopper = Hopper("arches");
  hopper.b50 = 0.1;  // far above the full outlet (20 mm)
  const auto r = ReduceOutletsWithSeeds({Case(1)}, Spec(), 2, std::ref(hopper));
  EXPECT_EQ(hopper.runs_at.count(0.02), 1u);
  EXPECT_DOUBLE_EQ(r[0].b_min_over_b, 1.0);
  EXPECT_NE(r[0].note.find("every run arched"), std::string::npos) << r[0].note;
}

TEST(ReplicateReduction, ReplaysOtherWindowsFromTheSameRuns) {
  LogisticHopper hopper = Hopper("replay");
  const auto r = ReduceOutletsWithSeeds({Case(1)}, Spec(), 2, std::ref(hopper));
  // by default: the window max_time and the cap, with the reduction's hold
  ASSERT_EQ(r[0].sensitivity.size(), 2u);
  EXPECT_DOUBLE_EQ(r[0].sensitivity[0].window, 0.15);
  EXPECT_DOUBLE_EQ(r[0].sensitivity[1].window, 0.2);
  // every synthetic run decides by 0.07 s: the same b50 at both windows and the reduction's own
  EXPECT_NEAR(r[0].sensitivity[0].curve.b50, r[0].probability->b50, 1e-12);
  EXPECT_NEAR(r[0].sensitivity[1].curve.b50, r[0].probability->b50, 1e-12);
  EXPECT_EQ(r[0].sensitivity[0].undecided, 0);
}

}  // namespace
}  // namespace silo::hopper

namespace silo::hopper {
namespace {

// The calibration study of the model tests below: the paper_demo hopper's target 0.73 b.
ArchingCalibrationStudy ModelStudy(std::uint64_t seed, int rounds) {
  ArchingCalibrationStudy study;
  study.scene = ReadScene(testing::kScenes + "paper_demo.toml");
  study.scene.fill.seed = seed;
  study.target.b_min_over_b = 0.73;
  study.fit.k_min = 3e4;
  study.fit.k_max = 5e5;
  study.fit.search.rounds = rounds;
  study.jobs = 2;
  study.reduction = Spec();
  return study;
}

// A model hopper whose P(arch | k) at the target outlet is a logistic in ln k (k50 [J/m^3], scale
// s), drawn per (k, seed); every run's (k, seed) is kept.
struct LogisticInK {
  double k50 = 1.2e5, s = 0.1;
  std::string root;
  int runs = 0;
  std::vector<std::pair<double, std::uint64_t>> tried;
  std::vector<std::string> operator()(const std::vector<HopperScene>& scenes) {
    std::vector<std::string> dirs;
    for (const HopperScene& sc : scenes) {
      EXPECT_NEAR(sc.geometry.outlet_diameter, 0.73 * 0.02, 1e-12);  // the target outlet
      const double k = sc.particle_particle.cohesion_energy_density;
      tried.emplace_back(k, sc.fill.seed);
      const double u = UniformOf(fmt::format("{:.17g} {}", k, sc.fill.seed));
      SyntheticRun r;
      r.max_time = sc.discharge.max_time;
      r.hold = sc.discharge.no_flow_hold;
      if (u < 1.0 / (1.0 + std::exp(-(std::log(k) - std::log(k50)) / s))) r.arch_at = 0.0205;
      dirs.push_back(fmt::format("{}/run{}", root, runs++));
      testing::WriteSyntheticRun(dirs.back(), r);
    }
    return dirs;
  }
};

// The calibration of k with replicate fills (arching_calibration.hpp) against a model whose
// P(arch | k) at the target outlet is a known logistic in ln k: k50 = 1.2e5 J/m^3, s = 0.1.
TEST(ReplicateCalibration, RecoversTheModelsK50InsideItsInterval) {
  const double k50 = 1.2e5;
  int covered = 0, replications = 10;
  LogisticInK model;
  for (int rep = 0; rep < replications; ++rep) {
    const ArchingCalibrationStudy study = ModelStudy(1 + 1000 * std::uint64_t(rep), 5);
    model.root = std::filesystem::path(testing::OutDir(fmt::format("calibration{}", rep)))
                     .parent_path()
                     .string();
    calibration::ArchingCohesionResult result;
    const ArchingSeedsResult seeds = CalibrateCohesionWithSeeds(study, std::ref(model), result);
    EXPECT_NEAR(result.k, 1.0 / seeds.curve.b50, 1e-9 * result.k);
    EXPECT_LT(result.k_low, result.k);
    EXPECT_GT(result.k_high, result.k);
    EXPECT_EQ(result.dem_runs, int(seeds.runs.size()));
    covered += result.k_low <= k50 && k50 <= result.k_high ? 1 : 0;
  }
  // expected 9 of 10 for a calibrated 90 % interval; 6 or fewer has a binomial probability of
  // 1.3 %
  EXPECT_GE(covered, 7) << covered;
}

// All runs share one outlet, so a seed used at two k would start both from the same inserted
// fill: every k must get fill seeds of its own.
TEST(ReplicateCalibration, EveryKHasFillSeedsOfItsOwn) {
  LogisticInK model;
  model.root = std::filesystem::path(testing::OutDir("calibration_seeds")).parent_path().string();
  calibration::ArchingCohesionResult result;
  CalibrateCohesionWithSeeds(ModelStudy(1, 4), std::ref(model), result);
  std::map<std::uint64_t, std::set<double>> ks_of_seed;
  std::set<double> ks;
  for (const auto& [k, seed] : model.tried) {
    ks_of_seed[seed].insert(k);
    ks.insert(k);
  }
  ASSERT_GE(ks.size(), 3u);  // the test means something only with several k
  for (const auto& [seed, at] : ks_of_seed) EXPECT_EQ(at.size(), 1u) << "seed " << seed;
}

TEST(ReplicateCalibration, ShippedStudyUsesSeedsAndRefusesAHalfwidth) {
  const std::string path =
      std::string(SILO_SOURCE_DIR) + "/studies/calibration/paper_k3_outlet_reduction.toml";
  const ArchingCalibrationStudy s = ReadArchingCalibrationStudy(path);
  EXPECT_EQ(s.reduction.seeds, 2);
  EXPECT_DOUBLE_EQ(s.reduction.RunTime(), 0.4);
  EXPECT_DOUBLE_EQ(s.target.halfwidth, 0.0);
  // with seeds the interval comes from the seed scatter: a halfwidth is refused, with its line
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("halfwidth = 0 "), 14, "halfwidth = 0.03 ");
  text.replace(text.find("../scenes/"), 10, std::string(SILO_SOURCE_DIR) + "/studies/scenes/");
  const std::string bad =
      (std::filesystem::path(testing::OutDir("calibration_halfwidth")).parent_path() / "bad.toml")
          .string();
  std::ofstream(bad) << text;
  try {
    ReadArchingCalibrationStudy(bad);
    ADD_FAILURE() << "a halfwidth with seeds was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("halfwidth"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace silo::hopper
