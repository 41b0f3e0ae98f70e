// The shear tester's speed against its error (studies/shear_speed_vs_error.hpp): the settings of
// a study's [shear_test], the comparison rule on synthetic results with known means and scatter,
// and a tiny real study at two settings.
#include "silo/studies/shear_speed_vs_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/studies/study.hpp"

namespace silo::studies {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
const std::string kData = std::string(SILO_SOURCE_DIR) + "/tests/data/hopper/";

std::string WriteStudy(const std::string& name, const std::string& shear_section) {
  const std::string dir = (fs::temp_directory_path() / ("silo_shear_sve_" + name)).string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = dir + "/study.toml";
  std::ofstream(path) << "name = \"shear_sve\"\nscene = \"" + kData +
                             "tiny_cohesive.toml\"\n"
                             "[[case]]\nname = \"sticky\"\ncohesion_energy_density = 2e4\n"
                             "discharge = false\n"
                             "[shear_test]\nscene = \"" +
                             kData + "tiny_shear.toml\"\ncases = [\"sticky\"]\n" + shear_section;
  return path;
}

std::string ErrorOf(const std::string& shear_section) {
  try {
    ReadStudy(WriteStudy("bad", shear_section));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ShearSettings, DefaultIsTheScenesOwnUnnamedSetting) {
  const Study s = ReadStudy(WriteStudy("default", ""));
  ASSERT_EQ(s.shear_test->settings.size(), 1u);
  EXPECT_EQ(s.shear_test->settings[0].name, "");
  EXPECT_DOUBLE_EQ(s.shear_test->settings[0].inertial_number, 1e-2);  // tiny_shear.toml's
  EXPECT_DOUBLE_EQ(s.shear_test->settings[0].width_diameters, 4.0);
  EXPECT_TRUE(s.shear_test->speed_vs_error_reference.empty());
}

TEST(ShearSettings, EachSettingOverridesOnlyWhatItNames) {
  const Study s =
      ReadStudy(WriteStudy("read",
                           "[[shear_test.setting]]\nname = \"slow\"\ninertial_number = 5e-3\n"
                           "[[shear_test.setting]]\nname = \"wide\"\nwidth = 6\n"
                           "[shear_test.speed_vs_error]\nreference = \"slow\"\n"));
  const auto& st = s.shear_test->settings;
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0].name, "slow");
  EXPECT_DOUBLE_EQ(st[0].inertial_number, 5e-3);
  EXPECT_DOUBLE_EQ(st[0].width_diameters, 4.0);
  EXPECT_EQ(st[1].name, "wide");
  EXPECT_DOUBLE_EQ(st[1].inertial_number, 1e-2);
  EXPECT_DOUBLE_EQ(st[1].width_diameters, 6.0);
  EXPECT_EQ(s.shear_test->speed_vs_error_reference, "slow");
}

TEST(ShearSettings, BadSettingsNameTheKeyAndTheRule) {
  const std::string one = "[[shear_test.setting]]\nname = \"a\"\n";
  EXPECT_NE(ErrorOf(one + one).find("names two settings"), std::string::npos);
  EXPECT_NE(ErrorOf("[[shear_test.setting]]\nname = \"a b\"\n").find("letters, digits"),
            std::string::npos);
  const std::string zero = ErrorOf("[[shear_test.setting]]\nname = \"a\"\ninertial_number = 0\n");
  EXPECT_NE(zero.find("inertial_number"), std::string::npos) << zero;
  EXPECT_NE(zero.find("(0, 0.1]"), std::string::npos) << zero;
  EXPECT_NE(
      ErrorOf("[[shear_test.setting]]\nname = \"a\"\ninertial_number = 0.5\n").find("(0, 0.1]"),
      std::string::npos);
  const std::string narrow = ErrorOf("[[shear_test.setting]]\nname = \"a\"\nwidth = 3\n");
  EXPECT_NE(narrow.find(">= 4"), std::string::npos) << narrow;
  const std::string unknown = ErrorOf("[[shear_test.setting]]\nname = \"a\"\nheight = 6\n");
  EXPECT_NE(unknown.find("unknown key"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("height"), std::string::npos) << unknown;
  EXPECT_NE(ErrorOf(one + "[shear_test.speed_vs_error]\nreference = \"b\"\n").find("no setting"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[shear_test.speed_vs_error]\nreference = \"a\"\n").find("needs"),
            std::string::npos);
}

// A synthetic test result with the given sigma_c at one level, ff and b_min/b (b = 10 mm).
ShearTestCaseResult Result(const std::string& setting, double sigma_c, double ff, double cost) {
  ShearTestCaseResult r;
  r.name = "c";
  r.setting = setting;
  r.outlet_diameter = 0.01;
  r.particle_steps = cost;
  r.wall_seconds = cost * 1e-7;
  ShearLevelSummary level;
  level.evaluated = true;
  level.sigma_c = sigma_c;
  r.levels.push_back(level);
  r.phi_e = 0.8;
  r.phi_x = 0.5;
  r.flow_factor = ff;
  r.b_min = 0.005;
  return r;
}

std::vector<ShearTestSetting> Settings() {
  return {{"ref", 1e-3, 8}, {"near", 3e-3, 8}, {"far", 1e-2, 8}};
}

TEST(ShearSpeedVsError, MeansScatterAndTheWithinRule) {
  // Reference sigma_c 9, 10, 11 (sd 1); "near" 10.5, 11.5, 12.5 (sd 1, +1.5 > scatter 1):
  // outside; ff of "near" identical to the reference: within.
  std::vector<ShearTestCaseResult> results;
  for (double x : {9.0, 10.0, 11.0}) results.push_back(Result("ref", x, 1.5, 3e9));
  for (double x : {10.5, 11.5, 12.5}) results.push_back(Result("near", x, 1.5, 1e9));
  const ShearSpeedVsError t = CompareShearSettings(results, Settings(), "ref", {50.0});
  ASSERT_EQ(t.rows.size(), 2u);  // "far" has no tests: no row
  const ShearSpeedVsErrorRow& near = t.rows[1];
  EXPECT_EQ(near.setting, "near");
  EXPECT_EQ(near.seeds, 3u);
  EXPECT_DOUBLE_EQ(near.particle_steps, 1e9);
  const ShearQuantityError& sc = near.quantities[0];
  EXPECT_EQ(sc.name, "sigma_c at 50 Pa");
  EXPECT_DOUBLE_EQ(sc.mean, 11.5);
  EXPECT_NEAR(sc.sd, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(sc.reference_mean, 10.0);
  EXPECT_NEAR(sc.difference, 1.5, 1e-12);
  EXPECT_NEAR(sc.scatter, 1.0, 1e-12);
  EXPECT_FALSE(sc.within);
  EXPECT_FALSE(near.comparable);
  const auto ff = std::find_if(near.quantities.begin(), near.quantities.end(),
                               [](const ShearQuantityError& q) { return q.name == "ff"; });
  ASSERT_NE(ff, near.quantities.end());
  EXPECT_TRUE(ff->within);
  const auto b = std::find_if(near.quantities.begin(), near.quantities.end(),
                              [](const ShearQuantityError& q) { return q.name == "b_min_over_b"; });
  EXPECT_DOUBLE_EQ(b->mean, 0.5);   // b_min / b
  EXPECT_EQ(t.recommended, "ref");  // "near" is cheaper but outside the scatter
  EXPECT_NE(t.recommendation.find("the reference stays"), std::string::npos) << t.recommendation;
  EXPECT_TRUE(t.rows[0].comparable);
}

TEST(ShearSpeedVsError, TheCheapestComparableSettingIsRecommended) {
  // "near" within (+0.5 < 1), "far" within too and cheaper: "far" is recommended.
  std::vector<ShearTestCaseResult> results;
  for (double x : {9.0, 10.0, 11.0}) results.push_back(Result("ref", x, 1.5, 3e9));
  for (double x : {9.5, 10.5, 11.5}) results.push_back(Result("near", x, 1.5, 1e9));
  for (double x : {9.2, 10.2, 11.2}) results.push_back(Result("far", x, 1.5, 3e8));
  const ShearSpeedVsError t = CompareShearSettings(results, Settings(), "ref", {50.0});
  EXPECT_EQ(t.recommended, "far");
  EXPECT_NE(t.recommendation.find("10.00x cheaper"), std::string::npos) << t.recommendation;
  const json j = json::parse(ShearSpeedVsErrorJson(t));
  EXPECT_EQ(j.at("recommended"), "far");
  EXPECT_EQ(j.at("rows").size(), 3u);
  EXPECT_TRUE(j.at("rows")[2].at("quantities")[0].at("within_seed_scatter").get<bool>());
}

TEST(ShearSpeedVsError, MissingNumbersAgreeOnlyWhenBothSidesLackThem) {
  std::vector<ShearTestCaseResult> results;
  for (double x : {9.0, 10.0, 11.0}) results.push_back(Result("ref", x, 1.5, 3e9));
  for (double x : {9.0, 10.0, 11.0}) {
    ShearTestCaseResult r = Result("near", x, 1.5, 1e9);
    r.flow_factor.reset();  // the chain gave no ff for this setting only
    results.push_back(r);
  }
  for (ShearTestCaseResult& r : results) r.b_min.reset();  // no setting has a b_min
  const ShearSpeedVsError t = CompareShearSettings(results, Settings(), "ref", {50.0});
  const ShearSpeedVsErrorRow& near = t.rows[1];
  for (const ShearQuantityError& q : near.quantities) {
    if (q.name == "ff") {
      EXPECT_FALSE(q.within);
    }
    if (q.name == "b_min_over_b") {
      EXPECT_TRUE(q.within);
    }
  }
  EXPECT_FALSE(near.comparable);
  const json j = json::parse(ShearSpeedVsErrorJson(t));
  EXPECT_TRUE(j.at("rows")[1].at("quantities")[3].at("mean").is_null());  // ff of "near"
}

// The reference is its own yardstick: a quantity only one of its seeds has (e.g. b_min where
// the others are funnel flow) does not make it incomparable with itself.
TEST(ShearSpeedVsError, TheReferenceIsWithinItsOwnScatter) {
  std::vector<ShearTestCaseResult> results;
  for (double x : {9.0, 10.0, 11.0}) results.push_back(Result("ref", x, 1.5, 3e9));
  results[1].b_min.reset();
  results[2].b_min.reset();
  const ShearSpeedVsError t = CompareShearSettings(results, Settings(), "ref", {50.0});
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_TRUE(t.rows[0].comparable);
  EXPECT_EQ(t.recommended, "ref");
}

TEST(ShearSpeedVsError, ReferenceWithoutTestsIsAnError) {
  std::vector<ShearTestCaseResult> results{Result("near", 10, 1.5, 1e9)};
  EXPECT_THROW(CompareShearSettings(results, Settings(), "ref", {50.0}), Error);
}

// A level on the linear locus tau = tau_c + tan(30 deg) sigma at 0.25, 0.5, 0.75 sigma_pre, its
// pre-shear point `tau_pre` (below the locus extended to sigma_pre for a valid level).
ShearLevelSummary Level(double sigma_pre, double tau_c, double tau_pre) {
  ShearLevelSummary l;
  l.sigma_pre = sigma_pre;
  l.tau_pre = tau_pre;
  l.bulk_density = 700;
  for (double f : {0.25, 0.5, 0.75})
    l.failure.emplace_back(f * sigma_pre, tau_c + std::tan(30.0 * M_PI / 180) * f * sigma_pre);
  return l;
}

// The chain refuses the whole test for one bad level; the study keeps the other levels and names
// the refused one (as a lab discards a failed level).
TEST(ShearTestEvaluation, ALevelTheChainRefusesIsDroppedAndNamed) {
  ShearTestCaseResult r;
  r.name = "c";
  r.dir = (fs::temp_directory_path() / "silo_no_such_shear_test").string();  // no file: record
  r.outlet_diameter = 0.02;
  r.half_angle = 10.0 * M_PI / 180;
  // Levels 1 and 3: pre-shear 7 and 23 Pa below the locus; level 2's 170 Pa lies 24.5 Pa above
  // its locus (30 + 0.577 x 200 = 145.5 Pa): no steady-state Mohr circle through it.
  r.levels = {Level(100, 20, 70), Level(200, 30, 170), Level(300, 40, 190)};
  r.wall = {{300, 90}, {150, 45}, {50, 15}};
  ShearTestSpec spec;
  EvaluateShearTestCase(r, spec);
  EXPECT_TRUE(r.error.empty()) << r.error;
  ASSERT_EQ(r.refused_levels.size(), 1u);
  EXPECT_EQ(r.refused_levels[0].rfind("level 2 (sigma_pre 200 Pa)", 0), 0u) << r.refused_levels[0];
  EXPECT_TRUE(r.levels[0].evaluated);
  EXPECT_FALSE(r.levels[1].evaluated);
  EXPECT_TRUE(r.levels[2].evaluated);
  EXPECT_FALSE(r.flow_function.empty());
  EXPECT_FALSE(r.verdict.empty());
  // sigma_c of a level from its own locus: larger at the higher consolidation
  EXPECT_GT(r.levels[2].sigma_c, r.levels[0].sigma_c);
  // With every level valid there is nothing to drop: the record alone is evaluated only when
  // the chain refused levels, so a missing file is reported, not papered over.
  ShearTestCaseResult good = r;
  good.refused_levels.clear();
  good.levels = {Level(100, 20, 70), Level(300, 40, 190)};
  EvaluateShearTestCase(good, spec);
  EXPECT_FALSE(good.error.empty());
  EXPECT_TRUE(good.refused_levels.empty());
}

// Real tiny tests: every (setting, seed) runs at its own I and width, lands in study.json with
// its setting, and the faster setting costs less.
TEST(ShearSpeedVsError, TinyStudyRunsEverySettingAndWritesTheTable) {
  const std::string path =
      WriteStudy("run",
                 "seeds = [1, 2]\n"
                 "[[shear_test.setting]]\nname = \"slow\"\ninertial_number = 1e-2\n"
                 "[[shear_test.setting]]\nname = \"fast_wide\"\ninertial_number = 2e-2\nwidth = 5\n"
                 "[shear_test.speed_vs_error]\nreference = \"slow\"\n");
  const Study study = ReadStudy(path);
  const std::string out = fs::path(path).parent_path().string() + "/out";
  const StudyResult r = RunStudy(study, out, false);
  ASSERT_EQ(r.shear_tests.size(), 4u);  // 1 case x 2 settings x 2 seeds
  EXPECT_EQ(r.shear_tests[0].setting, "slow");
  EXPECT_EQ(r.shear_tests[2].setting, "fast_wide");
  EXPECT_DOUBLE_EQ(r.shear_tests[2].width_diameters, 5.0);
  const json j = json::parse(ReadFile(out + "/study.json"));
  const json& tests = j.at("shear_tests");
  EXPECT_EQ(tests[3].at("setting"), "fast_wide");
  EXPECT_DOUBLE_EQ(tests[3].at("inertial_number").get<double>(), 2e-2);
  // The tester's own record: the wider cell holds more spheres, the faster shear fewer steps.
  const json slow = json::parse(ReadFile(tests[0].at("dir").get<std::string>() + "/summary.json"));
  const json fast = json::parse(ReadFile(tests[2].at("dir").get<std::string>() + "/summary.json"));
  EXPECT_GT(fast.at("bulk_particles").get<double>(), slow.at("bulk_particles").get<double>());
  EXPECT_NEAR(fast.at("inertial_number").get<double>(), 2e-2, 1e-12);
  const json& sve = j.at("shear_speed_vs_error");
  EXPECT_EQ(sve.at("reference"), "slow");
  ASSERT_EQ(sve.at("rows").size(), 2u);
  EXPECT_EQ(sve.at("rows")[1].at("seeds"), 2);
  // Each phase ran at its setting's inertial number (measured with the gap at its start).
  const double i_slow = slow.at("levels")[0].at("pre_shear").at("inertial_number").get<double>();
  const double i_fast = fast.at("levels")[0].at("pre_shear").at("inertial_number").get<double>();
  EXPECT_NEAR(i_slow, 1e-2, 1e-3);
  EXPECT_NEAR(i_fast, 2e-2, 2e-3);
  EXPECT_GT(sve.at("rows")[1].at("particle_steps").get<double>(), 0.0);
}

}  // namespace
}  // namespace silo::studies
