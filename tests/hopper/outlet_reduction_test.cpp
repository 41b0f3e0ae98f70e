// The outlet reduction's search logic against a model hopper with a known b_min(k) (no DEM): the
// short-fill rule of each run, the end checks, the seeded chain of cases in order of k, and what
// a known outcome at the full outlet saves; and the verdict of a single-run reduction's finished
// run (ArchedInRun) on run folders written by hand.
#include "silo/hopper/outlet_reduction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <tuple>

#include "silo/hopper/scene_io.hpp"
#include "silo/hopper/scene_variants.hpp"
#include "synthetic_run.hpp"
#include "test_paths.hpp"

namespace silo::hopper {
namespace {

using testing::kScenes;

// b_min = 5 mm + 3.5e-18 k^3 m (k in J/m^3): 14.6 mm = 0.73 x 20 mm at k = 1.4e5.
struct ModelHopper {
  int runs = 0, batches = 0;
  std::vector<double> fills;
  static double Bmin(double k) { return 0.005 + 3.5e-18 * k * k * k; }
  std::vector<bool> operator()(const std::vector<HopperScene>& scenes) {
    ++batches;
    std::vector<bool> out;
    for (const HopperScene& s : scenes) {
      ++runs;
      fills.push_back(s.fill.height);
      out.push_back(s.geometry.outlet_diameter < Bmin(s.particle_particle.cohesion_energy_density));
    }
    return out;
  }
};

HopperScene Base() { return ReadScene(kScenes + "paper_demo.toml"); }

ReductionCase Case(const std::string& name, double k) {
  HopperScene s = Base();
  s.particle_particle.cohesion_energy_density = s.particle_wall.cohesion_energy_density = k;
  return {name, s, std::nullopt, "", {}, {}, 0, 0, 0};
}

BminSpec Spec() {
  BminSpec spec;
  spec.lower_fraction = 0.2;
  spec.iterations = 3;
  spec.log_scale = true;
  spec.fill_height_factor = 2.0;
  return spec;
}

TEST(OutletReduction, ShortFillRunsFillTwoOutletWidthsAndStopOnceHalfHasLeft) {
  const HopperScene base = Base();
  const HopperScene s = OutletReductionScene(base, 0.012, Spec());
  EXPECT_DOUBLE_EQ(s.geometry.outlet_diameter, 0.012);
  EXPECT_NEAR(s.geometry.TopRadius(), base.geometry.TopRadius(), 1e-15);  // same cone top and angle
  EXPECT_DOUBLE_EQ(s.fill.height, 0.024);
  EXPECT_EQ(s.fill.count, 0u);
  EXPECT_EQ(s.discharge.end, DischargeEnd::kEmpty);
  EXPECT_DOUBLE_EQ(s.discharge.empty_fraction, 0.5);
  EXPECT_TRUE(s.output.field_times.empty());
  // Without the rule, the case's fill level is kept (the cone extends downwards).
  BminSpec full = Spec();
  full.fill_height_factor = 0;
  const HopperScene f = OutletReductionScene(base, 0.012, full);
  EXPECT_NEAR(f.fill.height - base.fill.height, f.geometry.cone_height - base.geometry.cone_height,
              1e-15);
  EXPECT_EQ(f.discharge.end, DischargeEnd::kStationary);
}

TEST(OutletReduction, JointBisectionBracketsEveryCase) {
  ModelHopper hopper;
  BminSpec spec = Spec();
  spec.iterations = 5;
  const auto r = ReduceOutlets({Case("floor", 0.0), Case("k3", 1.4e5)}, spec, 1, std::ref(hopper));
  ASSERT_EQ(r.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const double truth = ModelHopper::Bmin(i == 0 ? 0.0 : 1.4e5);
    EXPECT_LE(r[i].arches_at, truth) << r[i].note;
    EXPECT_GE(r[i].flows_at, truth) << r[i].note;
    EXPECT_NEAR(std::log(r[i].flows_at / r[i].arches_at), std::log(5.0) / 32.0, 1e-9);
    EXPECT_EQ(r[i].runs.size(),
              1u + 5u);  // the smallest outlet, then one per round (not the full one)
  }
  EXPECT_EQ(hopper.batches, 1 + 5);  // the end checks of both cases, then one batch per round
}

TEST(OutletReduction, SeededChainReusesTheBracketWhereTheCaseStillFlows) {
  ModelHopper hopper;
  BminSpec spec = Spec();
  spec.seed_from_previous = true;
  std::vector<ReductionCase> cases{Case("floor", 0.0), Case("weak", 2e3), Case("k3", 1.4e5)};
  for (auto& c : cases) {  // a discharge of a more cohesive case flowed at the full outlet
    c.arches_at_full = false;
    c.known_because = "test";
  }
  const auto r = ReduceOutlets(cases, spec, 2, std::ref(hopper));
  // floor: the smallest outlet, then 3 rounds of 2 points; weak: one run at floor's flowing outlet;
  // k3: one run there (arches), then rounds until its bracket is as narrow as floor's.
  EXPECT_EQ(r[0].runs.size(), 1u + 6u);
  ASSERT_EQ(r[1].runs.size(), 1u);
  EXPECT_DOUBLE_EQ(r[1].arches_at, r[0].arches_at);
  EXPECT_DOUBLE_EQ(r[1].flows_at, r[0].flows_at);
  EXPECT_NE(r[1].note.find("previous case's bracket holds"), std::string::npos) << r[1].note;
  const double truth = ModelHopper::Bmin(1.4e5);
  EXPECT_LE(r[2].arches_at, truth) << r[2].note;
  EXPECT_GE(r[2].flows_at, truth) << r[2].note;
  EXPECT_LE(r[2].flows_at / r[2].arches_at, r[0].flows_at / r[0].arches_at * (1 + 1e-9));
  EXPECT_GT(r[2].b_min_over_b, 0.5);
  EXPECT_EQ(hopper.runs, int(r[0].runs.size() + r[1].runs.size() + r[2].runs.size()));
  for (double h : hopper.fills) EXPECT_LE(h, 2.0 * 0.02 + 1e-12);
}

TEST(OutletReduction, TheFullOutletIsCheckedOnlyWhenEveryOutletTriedArched) {
  ModelHopper hopper;
  // b_min = 229 mm > b: every outlet arches, so the full outlet decides; unknown, it is run.
  const auto r = ReduceOutlets({Case("solid", 4e5)}, Spec(), 1, std::ref(hopper));
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].b_min_over_b, 1.0);
  EXPECT_NE(r[0].note.find("arches at the full outlet"), std::string::npos);
  EXPECT_EQ(r[0].runs.size(), 1u + 3u + 1u);  // the smallest, three rounds, then the full outlet
  EXPECT_DOUBLE_EQ(r[0].runs.back().first, 0.02);
  // Where the bracket ends below the full outlet, the known outcome is never asked for.
  int asked = 0;
  ReductionCase c = Case("k3", 1.4e5);
  c.full_outcome = [&]() -> std::optional<std::pair<bool, std::string>> {
    ++asked;
    return std::make_pair(false, std::string("test"));
  };
  const auto k3 = ReduceOutlets({c}, Spec(), 1, std::ref(hopper));
  EXPECT_EQ(asked, 0);
  EXPECT_LT(k3[0].flows_at, 0.02);
  // A case whose outlets all arch asks once, and a known flow keeps the bracket at the full outlet.
  ReductionCase solid = Case("solid", 4e5);
  solid.full_outcome = c.full_outcome;
  const auto s = ReduceOutlets({solid}, Spec(), 1, std::ref(hopper));
  EXPECT_EQ(asked, 1);
  EXPECT_DOUBLE_EQ(s[0].flows_at, 0.02);
  EXPECT_LT(s[0].b_min_over_b, 1.0);
}

TEST(OutletReduction, BminTableRules) {
  const auto bad = [](const std::string& body) {
    const InputTable t = InputTable::ParseString(body, "bmin.toml");
    return ReadBminSpec(t, false);
  };
  EXPECT_THROW(bad("fill_height_factor = 0.1\n"), InputError);
  EXPECT_THROW(bad("scale = \"logarithmic\"\n"), InputError);
  EXPECT_THROW(bad("points_per_round = 99\n"), InputError);
  const BminSpec s = bad("fill_height_factor = 2.5\nscale = \"log\"\nseed_from_previous = true\n");
  EXPECT_DOUBLE_EQ(s.fill_height_factor, 2.5);
  EXPECT_TRUE(s.log_scale);
  EXPECT_TRUE(s.seed_from_previous);
}

// ArchedInRun, the verdict of the single-run reduction, the cohesion calibration and the fill
// checks: a run arched if its no-flow detector fired, or if less than 10 % of its fill left by the
// end (outlet_reduction.hpp, outlet_verdict.hpp's "fraction" rule: a trickle through a jammed
// outlet is not a discharge). Synthetic runs of 1000 grains flowing at 2e4 grains/s, then
// trickling at 200 grains/s above the 1 mm/s no-flow velocity (so the detector never fires) up to
// a 0.2 s cap: trickling from 2 ms, 40 + 200 x 0.198 = 79.6 grains leave (8 %: arched); from 4 ms,
// 80 + 200 x 0.196 = 119.2 (12 %: not arched, though it never emptied either).
TEST(OutletReduction, ArchedInRunCountsATrickleAsAnArch) {
  const std::string root = testing::OutDir("arched_in_run");
  std::filesystem::remove_all(root);
  auto verdict = [&](const std::string& name, const testing::SyntheticRun& r) {
    testing::WriteSyntheticRun(root + "/" + name, r);
    const RunRecord rec = ReadRunRecordIn(root + "/" + name);
    return std::make_tuple(ArchedInRun(root + "/" + name), rec.arched,
                           rec.discharged_mass / rec.initial_mass);
  };
  testing::SyntheticRun trickle;
  trickle.max_time = 0.2;
  trickle.trickle_after = 0.002;
  const auto [t_arched, t_detector, t_out] = verdict("trickle_8", trickle);
  EXPECT_NEAR(t_out, 0.0796, 1e-3);  // the count above (1e-3: the trickle's last sample)
  EXPECT_FALSE(t_detector);          // the detector did not fire: the trickle branch decides
  EXPECT_TRUE(t_arched);
  trickle.trickle_after = 0.004;
  const auto [u_arched, u_detector, u_out] = verdict("trickle_12", trickle);
  EXPECT_NEAR(u_out, 0.1192, 1e-3);
  EXPECT_FALSE(u_detector);
  EXPECT_FALSE(u_arched);
  testing::SyntheticRun arch;  // stops for good at 10 ms: the detector fires after its hold
  arch.arch_at = 0.01;
  const auto [a_arched, a_detector, a_out] = verdict("arch", arch);
  EXPECT_TRUE(a_detector);
  EXPECT_GT(a_out, 0.1);  // 20 % left before the arch: arched by the detector, not the fraction
  EXPECT_TRUE(a_arched);
  const auto [f_arched, f_detector, f_out] = verdict("flow", testing::SyntheticRun{});
  EXPECT_FALSE(f_detector);
  EXPECT_GE(f_out, 0.5);  // half the fill out: it flowed
  EXPECT_FALSE(f_arched);
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace silo::hopper
