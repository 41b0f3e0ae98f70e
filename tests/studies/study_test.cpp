// Studies: the file format, outlet reduction at constant half-angle, and a tiny real study whose
// rerun is served entirely from the run cache.
#include "silo/studies/study.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/outlet_reduction.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::studies {

using namespace hopper;
namespace {

const std::string kStudies = std::string(SILO_SOURCE_DIR) + "/studies/";

std::string WriteStudy(const std::string& name, const std::string& text) {
  // One folder per process: worktrees that run the suite at the same time do not share it.
  const auto dir =
      std::filesystem::temp_directory_path() / ("silo_study_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(Study, ShippedStudiesParse) {
  const Study s = ReadStudy(kStudies + "paper.toml");
  ASSERT_EQ(s.cases.size(), 7u);
  EXPECT_EQ(s.jobs, 2);
  auto k = [&](const std::string& name) {
    for (const auto& c : s.cases)
      if (c.name == name) return *c.cohesion_energy_density;
    ADD_FAILURE() << "no case " << name;
    return 0.0;
  };
  // The literal reading: Table 1 x 0.0177; the calibrated one keeps Table 1's ratios 0.2 : 1 : 3.3.
  EXPECT_NEAR(k("k3_literal"), 0.0177 * 3.3e6, 0.01 * 5.84e4);
  EXPECT_NEAR(k("k1") / k("k3"), 0.2 / 3.3, 0.01 * 0.2 / 3.3);
  EXPECT_NEAR(k("k2") / k("k3"), 1.0 / 3.3, 0.01 / 3.3);
  EXPECT_DOUBLE_EQ(k("floor"), 0.0);
  ASSERT_TRUE(s.bmin.has_value());
  EXPECT_EQ(s.bmin->cases.size(), 7u);
  EXPECT_FALSE(s.bmin->seed_from_previous);  // replicate reductions start each case anew
  EXPECT_TRUE(s.bmin->log_scale);
  EXPECT_DOUBLE_EQ(s.bmin->fill_height_factor, 2.0);
  // Replicate fills (issue 33): the verdict rule runs to the cap, k3 has its own budget.
  EXPECT_EQ(s.bmin->seeds, 4);
  EXPECT_DOUBLE_EQ(s.bmin->RunTime(), 0.4);
  EXPECT_DOUBLE_EQ(s.bmin->max_time, 0.15);
  for (const auto& c : s.cases)
    if (c.name == "k3") {
      EXPECT_EQ(c.bmin_seeds, 2);
      EXPECT_EQ(c.bmin_max_runs, 6);
      EXPECT_EQ(c.bmin_start.size(), 2u);
    }
  EXPECT_NO_THROW(ReadStudy(kStudies + "floor_b40.toml"));
  EXPECT_NO_THROW(ReadStudy(kStudies + "bmin_verdict_floor.toml"));
  EXPECT_NO_THROW(ReadStudy(kStudies + "bmin_verdict_k3.toml"));
  EXPECT_NO_THROW(ReadStudy(kStudies + "speed_vs_error_strong.toml"));
  EXPECT_NO_THROW(ReadStudy(kStudies + "paper_full.toml"));
  const Study v = ReadStudy(kStudies + "speed_vs_error.toml");
  ASSERT_TRUE(v.speed_vs_error.has_value());
  EXPECT_EQ(v.speed_vs_error->reference, "reference");
  // The reference is 10x stiffer with k rescaled by 10^(2/3) (same sjkr pull-off force).
  const HopperScene ref = ApplyCase(v.base, v.cases[0]);
  EXPECT_NEAR(ref.particle_particle.cohesion_energy_density,
              v.base.particle_particle.cohesion_energy_density * std::cbrt(100.0), 1e-9);
  // "soft_no_rescale": the soft modulus with the reference's k.
  EXPECT_NEAR(ApplyCase(v.base, v.cases[3]).particle_particle.cohesion_energy_density,
              ref.particle_particle.cohesion_energy_density,
              1e-3 * ref.particle_particle.cohesion_energy_density);
  EXPECT_FALSE(ApplyCase(v.base, v.cases[4]).drag);
}

TEST(Study, OutletReductionKeepsTheConeTopAndAngle) {
  const HopperScene base = ReadScene(kStudies + "scenes/paper_small.toml");
  const HopperScene s = WithOutlet(base, 0.005);
  EXPECT_DOUBLE_EQ(s.geometry.outlet_diameter, 0.005);
  EXPECT_DOUBLE_EQ(s.geometry.half_angle, base.geometry.half_angle);
  EXPECT_NEAR(s.geometry.TopRadius(), base.geometry.TopRadius(), 1e-15);
  EXPECT_NEAR(s.fill.height - base.fill.height, s.geometry.cone_height - base.geometry.cone_height,
              1e-15);
}

TEST(Study, BadStudiesNameTheKey) {
  const std::string scene = "scene = \"" + kStudies + "scenes/small_free_flowing.toml\"\n";
  EXPECT_THROW(
      ReadStudy(WriteStudy("none.toml", "scene = \"nowhere.toml\"\n[[case]]\nname = \"a\"\n")),
      InputError);
  try {
    ReadStudy(WriteStudy("bmin.toml", scene + "[[case]]\nname = \"a\"\n[bmin]\ncases = [\"b\"]\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "bmin.cases");
    EXPECT_NE(e.rule().find("names no [[case]]: b"), std::string::npos);
  }
  try {
    ReadStudy(WriteStudy("unknown.toml", scene + "[[case]]\nname = \"a\"\ncohesion = 3\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "case[0].cohesion");
  }
  try {  // seeding from the previous case needs cases in order of increasing k
    ReadStudy(WriteStudy("order.toml",
                         scene + "[[case]]\nname = \"a\"\ncohesion_energy_density = 2e4\n"
                                 "[[case]]\nname = \"b\"\ncohesion_energy_density = 1e4\n"
                                 "[bmin]\ncases = [\"a\", \"b\"]\nseed_from_previous = true\n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.rule().find("increasing cohesion energy density"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadStudy(WriteStudy("jobs.toml", scene + "jobs = 0\n[[case]]\nname = \"a\"\n")),
               InputError);
}

TEST(Study, TinyBisectionStudyAndItsCachedRerun) {
  // small_free_flowing discharges through its 8 mm outlet; 2.2 mm (2.2 d) cannot pass a steady
  // flow: the bisection brackets b_min between them. The rerun finds every run in the cache.
  const std::string path =
      WriteStudy("tiny.toml",
                 "name = \"tiny\"\nscene = \"" + kStudies +
                     "scenes/small_free_flowing.toml\"\n"
                     "[[case]]\nname = \"dry\"\n[bmin]\ncases = [\"dry\"]\nlower_fraction = 0.27\n"
                     "iterations = 1\nno_flow_hold = 0.03\nmax_time = 0.08\n");
  const Study study = ReadStudy(path);
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("silo_study_test_" + std::to_string(::getpid())) / "tiny_out")
                              .string();
  std::filesystem::remove_all(out);
  const StudyResult first = RunStudy(study, out, false);
  ASSERT_EQ(first.bmin.size(), 1u);
  const BminResult& b = first.bmin[0];
  EXPECT_GT(b.bracket_low, 0.0) << b.note;  // 2.2 d jams: the bracket has a lower end
  EXPECT_LE(b.bracket_low, b.b_min_over_b);
  EXPECT_LE(b.b_min_over_b, b.bracket_high);
  EXPECT_GT(first.dem_runs, 0);
  const auto j = nlohmann::json::parse(ReadFile(out + "/study.json"));
  EXPECT_EQ(j["cases"].size(), 1u);
  EXPECT_TRUE(j["cases"][0].contains("tomas_fit"));
  const StudyResult again = RunStudy(study, out, false);
  EXPECT_EQ(again.dem_runs, 0);
  EXPECT_EQ(again.cached_runs, first.dem_runs + first.cached_runs);
  EXPECT_DOUBLE_EQ(again.bmin[0].b_min_over_b, b.b_min_over_b);
}

// The short-fill check (silo study --check-fill): every outlet the case's reduction evaluated is
// run again with the case's full fill, and each pair's verdicts are reported. On the tiny cohesive
// hopper (k = 6e4 J/m^3, 3 outlets, short fills 1.5 b' above the outlet against the scene's 9 mm):
// the points are the reduction's own runs and verdicts; each full-fill verdict is that of the same
// run made here directly (RunHopper on OutletReductionScene with fill_height_factor = 0, read by
// the fraction rule of outlet_reduction.hpp: arched, or less than 10 % of the fill out); the full
// fills hold more grains; same_bracket is whether every pair agrees.
TEST(Study, FillCheckRerunsEveryEvaluatedOutletWithTheFullFill) {
  const std::string path = WriteStudy(
      "fill_check.toml",
      "name = \"fill_check\"\nscene = \"" + std::string(SILO_SOURCE_DIR) +
          "/tests/data/hopper/tiny_cohesive.toml\"\njobs = 2\n"
          "[[case]]\nname = \"known\"\ncohesion_energy_density = 6e4\ndischarge = false\n"
          "[bmin]\ncases = [\"known\"]\nlower_fraction = 0.5\niterations = 2\nscale = \"log\"\n"
          "fill_height_factor = 1.5\nno_flow_hold = 0.03\nmax_time = 0.08\n");
  Study study = ReadStudy(path);
  study.fill_check_cases = {"known"};
  const std::string out = (std::filesystem::temp_directory_path() /
                           ("silo_study_test_" + std::to_string(::getpid())) / "fill_check_out")
                              .string();
  std::filesystem::remove_all(out);
  const StudyResult result = RunStudy(study, out, false);
  ASSERT_EQ(result.bmin.size(), 1u);
  ASSERT_EQ(result.fill_checks.size(), 1u);
  const FillCheck& check = result.fill_checks[0];
  EXPECT_EQ(check.name, "known");
  const auto& runs = result.bmin[0].runs;
  ASSERT_EQ(check.points.size(), runs.size());
  ASSERT_GE(runs.size(), 2u);
  BminSpec full = *study.bmin;
  full.fill_height_factor = 0;
  const HopperScene scene = ApplyCase(study.base, study.cases[0]);
  bool same = true;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const FillCheckPoint& p = check.points[k];
    EXPECT_EQ(p.outlet, runs[k].first);
    EXPECT_EQ(p.arched_short, runs[k].second) << "outlet " << p.outlet;
    hopper::RunOptions o;
    o.out_dir = out + "/direct_" + std::to_string(k);
    o.progress = false;
    const RunSummary direct = RunHopper(OutletReductionScene(scene, p.outlet, full), o);
    ASSERT_TRUE(direct.completed);
    const bool arched = direct.arched || direct.discharged_mass < 0.1 * direct.initial_mass;
    EXPECT_EQ(p.arched_full, arched) << "outlet " << p.outlet;
    same = same && p.arched_short == p.arched_full;
  }
  EXPECT_EQ(check.same_bracket, same);
  EXPECT_GT(check.particles_short, 0.0);
  EXPECT_GT(check.particles_full, check.particles_short);
  EXPECT_GT(check.particle_steps_full, 0.0);
  const auto j = nlohmann::json::parse(ReadFile(out + "/study.json"));
  ASSERT_TRUE(j.contains("fill_checks"));
  EXPECT_EQ(j["fill_checks"][0]["same_bracket"].get<bool>(), check.same_bracket);
  EXPECT_EQ(j["fill_checks"][0]["points"].size(), runs.size());
  RecordProperty("same_bracket", check.same_bracket ? "true" : "false");
}

}  // namespace
}  // namespace silo::studies
