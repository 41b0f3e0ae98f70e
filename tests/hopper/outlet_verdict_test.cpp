// The three outcomes of an outlet-reduction run and the undecided rules (outlet_verdict.hpp),
// replayed from run folders whose outcome is known by construction; shorter holds and windows
// from a run made with longer ones; and the replay against a real DEM run's own end.
#include "silo/hopper/outlet_verdict.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "silo/core/error.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/outlet_reduction.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"
#include "synthetic_run.hpp"
#include "test_paths.hpp"

namespace silo::hopper {
namespace {

using testing::SyntheticRun;
using testing::WriteSyntheticRun;

// A reduction run's scene with the synthetic run's settings (what ReplayVerdict checks).
HopperScene SceneOf(const SyntheticRun& r) {
  HopperScene s;
  s.discharge.max_time = r.max_time;
  s.discharge.no_flow_hold = r.hold;
  s.discharge.no_flow_velocity = 1e-3;
  s.discharge.empty_fraction = 0.5;
  s.output.timeseries_interval = r.interval;
  return s;
}

VerdictRule RuleOf(const SyntheticRun& r) {
  VerdictRule rule;
  rule.window = r.max_time;
  rule.no_flow_hold = r.hold;
  return rule;
}

std::string Dir(const std::string& name) { return testing::OutDir("verdict_" + name); }

TEST(OutletVerdict, FlowedWhenHalfTheFillHasLeft) {
  SyntheticRun r;  // 2e4 grains/s: half of 1000 out after 25 ms
  const std::string dir = Dir("flowed");
  WriteSyntheticRun(dir, r);
  const RunVerdict v = ReplayVerdict(dir, SceneOf(r), RuleOf(r));
  EXPECT_EQ(v.outcome, RunOutcome::kFlowed);
  EXPECT_FALSE(v.arched);
  EXPECT_NEAR(v.time, 0.026, 1e-9);  // the first sample with fewer than 500 left (501 at 25 ms)
  EXPECT_NEAR(v.grains, 520, 0.5);
}

TEST(OutletVerdict, ArchedAfterTheHoldAndCountsTheGrainsThatLeft) {
  SyntheticRun r;
  r.arch_at = 0.0105;  // 200 grains out, then nothing (times off the 1 ms grid: no ties)
  const std::string dir = Dir("arched");
  WriteSyntheticRun(dir, r);
  const RunVerdict v = ReplayVerdict(dir, SceneOf(r), RuleOf(r));
  EXPECT_EQ(v.outcome, RunOutcome::kArched);
  EXPECT_TRUE(v.arched);
  EXPECT_NEAR(v.time, 0.061, 1e-9);  // below from 11 ms, for the 49.5 ms hold
  EXPECT_NEAR(v.grains, 200, 0.5);
  EXPECT_NEAR(v.discharged_fraction, 0.2, 1e-12);
  // A shorter hold from the same run decides earlier; a longer one than the run's is refused.
  VerdictRule shorter = RuleOf(r);
  shorter.no_flow_hold = 0.0195;
  EXPECT_NEAR(ReplayVerdict(dir, SceneOf(r), shorter).time, 0.031, 1e-9);
  VerdictRule longer = RuleOf(r);
  longer.no_flow_hold = 0.2;
  EXPECT_THROW(ReplayVerdict(dir, SceneOf(r), longer), InvalidParameters);
}

TEST(OutletVerdict, UndecidedAtTheWindowThenDecidedByTheCap) {
  SyntheticRun r;
  r.flow_rate = 1500;  // 150 grains by 0.1 s, then a trickle of 15/s
  r.trickle_after = 0.1005;
  r.arch_at = 0.3005;  // and an arch at 0.3 s, seen at 0.351 s
  const std::string dir = Dir("undecided");
  WriteSyntheticRun(dir, r);
  VerdictRule at_window = RuleOf(r);
  at_window.window = 0.15;
  const RunVerdict w = ReplayVerdict(dir, SceneOf(r), at_window);
  EXPECT_EQ(w.outcome, RunOutcome::kUndecided);
  EXPECT_NEAR(w.time, 0.15, 1e-12);
  // fraction rule: 15.075 % of the fill out (150 + 0.05 s x 15/s), above 10 %: flowed
  EXPECT_NEAR(w.discharged_fraction, 0.15075, 1e-9);
  EXPECT_FALSE(w.arched);
  at_window.undecided_fraction = 0.2;
  EXPECT_TRUE(ReplayVerdict(dir, SceneOf(r), at_window).arched);
  // rate rule: the last quarter's ~0.6 grains against the first quarter's 55.5: dying out
  at_window.undecided = UndecidedRule::kRate;
  EXPECT_TRUE(ReplayVerdict(dir, SceneOf(r), at_window).arched);
  at_window.undecided = UndecidedRule::kFlowed;
  EXPECT_FALSE(ReplayVerdict(dir, SceneOf(r), at_window).arched);
  // continued to the cap, the same run arched: the outcome is not the window's
  const RunVerdict c = ReplayVerdict(dir, SceneOf(r), RuleOf(r));
  EXPECT_EQ(c.outcome, RunOutcome::kArched);
  EXPECT_NEAR(c.time, 0.351, 1e-9);
}

TEST(OutletVerdict, RateRuleKeepsASteadyFlowFlowing) {
  SyntheticRun r;
  r.flow_rate = 500;  // steady, never half out within 0.4 s (200 grains)
  const std::string dir = Dir("steady");
  WriteSyntheticRun(dir, r);
  VerdictRule rule = RuleOf(r);
  rule.undecided = UndecidedRule::kRate;
  const RunVerdict v = ReplayVerdict(dir, SceneOf(r), rule);
  EXPECT_EQ(v.outcome, RunOutcome::kUndecided);
  EXPECT_FALSE(v.arched);
  rule.undecided = UndecidedRule::kFraction;  // 20 % out: flowed by the fraction rule as well
  EXPECT_FALSE(ReplayVerdict(dir, SceneOf(r), rule).arched);
  rule.undecided_fraction = 0.25;
  EXPECT_TRUE(ReplayVerdict(dir, SceneOf(r), rule).arched);
}

// The no-flow hold ends on the window's last sample: the run says "max_time reached" and records
// the arch; the replay calls it arched (an arch by the window).
TEST(OutletVerdict, AnArchOnTheLastSampleIsAnArch) {
  SyntheticRun r;
  r.flow_rate = 500;   // 175 grains by 0.35 s: never half the fill
  r.arch_at = 0.3505;  // the velocity is below from the 0.351 s sample on
  r.hold = 0.0485;     // 0.4 - 0.351 = 0.049 >= 0.0485: it fires on the last sample, t = 0.4 s
  const std::string dir = Dir("last_sample");
  WriteSyntheticRun(dir, r);
  const RunRecord record = ReadRunRecordIn(dir);
  EXPECT_EQ(record.end_reason, "max_time reached");
  const RunVerdict v = ReplayVerdict(dir, SceneOf(r), RuleOf(r));
  EXPECT_EQ(v.outcome, RunOutcome::kArched);
  EXPECT_NEAR(v.time, 0.4, 1e-9);
}

TEST(OutletVerdict, RefusesAWindowBeyondTheRunAndADamagedSeries) {
  SyntheticRun r;
  r.flow_rate = 500;
  const std::string dir = Dir("refuse");
  WriteSyntheticRun(dir, r);
  VerdictRule rule = RuleOf(r);
  rule.window = 0.5;  // the run stopped at 0.4 s
  EXPECT_THROW(ReplayVerdict(dir, SceneOf(r), rule), InvalidParameters);
  // a series cut short before any end
  const CsvTable ts = CsvTable::Read(dir + "/timeseries.csv");
  CsvWriter cut(ts.columns);
  for (std::size_t i = 0; i < 100; ++i) cut.AddRow(ts.rows[i]);
  cut.Write(dir + "/timeseries.csv");
  EXPECT_THROW(ReplayVerdict(dir, SceneOf(r), RuleOf(r)), InputError);
}

TEST(OutletVerdict, RuleIsDescribedWithItsNumbers) {
  VerdictRule rule;
  rule.window = 0.4;
  const std::string text = rule.Describe();
  EXPECT_NE(text.find("1 mm/s for 0.05 s"), std::string::npos) << text;  // the default hold
  EXPECT_NE(text.find("undecided at 0.4 s: arched if less than 10 % of the fill left"),
            std::string::npos)
      << text;
  EXPECT_EQ(UndecidedRuleNamed("rate"), UndecidedRule::kRate);
  EXPECT_THROW(UndecidedRuleNamed("coin"), InvalidParameters);
}

// A real short-fill DEM run of the small cohesive scene: the replay with the run's own settings
// gives the run's own end (the replay is the run's end check, not a second opinion).
TEST(OutletVerdict, ReplayGivesTheEndOfARealRun) {
  const HopperScene base = ReadScene(testing::kScenes + "small_cohesive.toml");
  BminSpec spec;
  spec.fill_height_factor = 2.0;
  spec.max_time = 0.1;
  spec.no_flow_hold = 0.03;
  for (double fraction : {0.35, 1.0}) {
    const HopperScene s =
        OutletReductionScene(base, fraction * base.geometry.outlet_diameter, spec);
    RunOptions o;
    o.out_dir = testing::OutDir(fmt::format("verdict_real_{}", fraction));
    const RunSummary summary = RunHopper(s, o);
    ASSERT_TRUE(summary.completed);
    const RunRecord record = ReadRunRecordIn(o.out_dir);
    const RunVerdict v = ReplayVerdict(o.out_dir, s, VerdictRuleOf(s, spec));
    EXPECT_EQ(v.outcome == RunOutcome::kArched, record.arched) << record.end_reason;
    if (record.end_reason.rfind("hopper empty", 0) == 0) {
      EXPECT_EQ(v.outcome, RunOutcome::kFlowed);
    }
    if (v.outcome == RunOutcome::kUndecided) {
      EXPECT_EQ(record.end_reason, "max_time reached");
    }
  }
}

}  // namespace
}  // namespace silo::hopper
