// The study's shear-test step (hopper/study_shear_test.hpp) on a tiny, fast cell: the test runs on
// the case's own material, is evaluated by the Jenike chain for the case's cone, lands in
// study.json beside the outlet reduction, and a rerun is served from the cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/studies/study.hpp"

namespace silo::studies {

using namespace hopper;
namespace {

namespace fs = std::filesystem;
const std::string kData = std::string(SILO_SOURCE_DIR) + "/tests/data/hopper/";

std::string WriteStudy(const std::string& dir, const std::string& text) {
  fs::create_directories(dir);
  const std::string path = dir + "/study.toml";
  std::ofstream(path) << text;
  return path;
}

std::string StudyText(const std::string& shear_section) {
  return "name = \"shear_step\"\nscene = \"" + kData +
         "tiny_cohesive.toml\"\n"
         "[[case]]\nname = \"sticky\"\ncohesion_energy_density = 2e4\ndischarge = false\n"
         "[[case]]\nname = \"free\"\ncohesion_energy_density = 0\ndischarge = false\n" +
         shear_section;
}

// The Jenike construction of one level, evaluated here from the tester's measured points
// (Schulze, "Powders and Bulk Solids", ch. 3; Jenike 1964), without the chain under test: the
// least-squares line through the shear-to-failure points, and the steady-state Mohr circle
// through the pre-shear point tangent to that line, found by bisection on its centre (the chain
// solves a quadratic).
struct LevelOracle {
  bool above = false;  // the pre-shear point lies above the locus: no tangent circle exists
  double phi = 0, tau_c = 0, sigma_1 = 0, sigma_2 = 0, sigma_c = 0, phi_e = 0;
};

LevelOracle EvaluateLevel(const ShearLevelSummary& l) {
  LevelOracle o;
  const double n = double(l.failure.size());
  double mx = 0, my = 0;
  for (const auto& [x, y] : l.failure) {
    mx += x / n;
    my += y / n;
  }
  double sxx = 0, sxy = 0;
  for (const auto& [x, y] : l.failure) {
    sxx += (x - mx) * (x - mx);
    sxy += (x - mx) * (y - my);
  }
  const double slope = sxy / sxx;
  o.tau_c = my - slope * mx;
  o.phi = std::atan(slope);
  // A circle centred on the sigma axis and tangent to the line from below lies under it, so a
  // pre-shear point above the line is on none of them.
  o.above = l.tau_pre > slope * l.sigma_pre + o.tau_c;
  if (o.above) return o;
  // Centre p, radius R(p) = distance from (p, 0) to the line = (p tan phi + tau_c) cos phi;
  // f(p) = |pre - (p, 0)|^2 - R(p)^2 is a parabola opening upwards (cos^2 phi > 0). Its smaller
  // root (the tangent point on the measured part of the locus) lies between p = 0, where f > 0
  // for a pre-shear point away from the origin, and the vertex, where f < 0.
  const double sn = std::sin(o.phi), cs = std::cos(o.phi);
  const auto radius = [&](double p) { return (p * std::tan(o.phi) + o.tau_c) * cs; };
  const auto f = [&](double p) {
    const double r = radius(p);
    return (l.sigma_pre - p) * (l.sigma_pre - p) + l.tau_pre * l.tau_pre - r * r;
  };
  const double a = o.tau_c / std::tan(o.phi);
  double lo = 0, hi = (l.sigma_pre + a * sn * sn) / (cs * cs);
  EXPECT_GT(f(lo), 0.0);
  EXPECT_LT(f(hi), 0.0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? lo : hi) = mid;
  }
  const double p = 0.5 * (lo + hi), r = radius(p);
  o.sigma_1 = p + r;
  o.sigma_2 = p - r;
  o.phi_e = std::asin(r / p);
  // The unconfined circle through the origin, tangent to the locus: its diameter s satisfies
  // (s/2 tan phi + tau_c) cos phi = s/2.
  o.sigma_c = std::max(0.0, o.tau_c * cs / (0.5 - 0.5 * sn));
  return o;
}

// Tolerance of the comparisons with the chain: the chain reads the points from the
// shear_test.toml the step wrote (9 significant digits), the oracle from summary.json (17); the
// Mohr circle of two-point loci amplifies that rounding by up to sigma / (sigma_2 - sigma_1) of
// the points, ~10 here, so 1e-6 relative.
constexpr double kRel = 1e-6;

// One case's result against the oracle: the chain refuses exactly the points whose pre-shear
// point lies above the locus (saying so in study.json), and otherwise gives the oracle's levels.
void ExpectJenikeValuesOf(const ShearTestCaseResult& r, const nlohmann::json& j) {
  bool any_above = false;
  std::vector<LevelOracle> oracle;
  for (const ShearLevelSummary& l : r.levels) {
    oracle.push_back(EvaluateLevel(l));
    any_above = any_above || oracle.back().above;
  }
  ASSERT_EQ(r.levels.size(), 2u);
  EXPECT_EQ(r.wall.size(), 1u);
  if (any_above) {
    EXPECT_NE(r.error.find("pre-shear point lies above the fitted yield locus"), std::string::npos)
        << r.name << ": " << r.error;
    EXPECT_TRUE(j.contains("jenike_error")) << r.name;
    EXPECT_FALSE(j.contains("b_min_over_b")) << r.name;
    return;
  }
  ASSERT_EQ(r.error, "") << r.name;
  EXPECT_FALSE(j.contains("jenike_error")) << r.name;
  for (std::size_t i = 0; i < r.levels.size(); ++i) {
    const ShearLevelSummary& l = r.levels[i];
    const LevelOracle& o = oracle[i];
    ASSERT_TRUE(l.evaluated) << r.name << " level " << i;
    EXPECT_NEAR(l.phi_lin / o.phi, 1.0, kRel) << r.name << " level " << i;
    EXPECT_NEAR(l.tau_c / o.tau_c, 1.0, kRel) << r.name << " level " << i;
    EXPECT_NEAR(l.sigma_1 / o.sigma_1, 1.0, kRel) << r.name << " level " << i;
    EXPECT_NEAR(l.sigma_2 / o.sigma_2, 1.0, kRel) << r.name << " level " << i;
    EXPECT_NEAR(l.sigma_c / o.sigma_c, 1.0, kRel) << r.name << " level " << i;
    EXPECT_NEAR(l.phi_e / o.phi_e, 1.0, kRel) << r.name << " level " << i;
  }
  // The flow function of two levels is the line through their (sigma_1, sigma_c).
  const double slope =
      (oracle[1].sigma_c - oracle[0].sigma_c) / (oracle[1].sigma_1 - oracle[0].sigma_1);
  const double intercept = oracle[0].sigma_c - slope * oracle[0].sigma_1;
  // The slope to 1e-6 of sigma_c over the levels' spread in sigma_1 (sigma_c of two levels
  // may be nearly equal, so a relative bound on the slope itself would be loose or wrong).
  EXPECT_NEAR(r.flow_function_slope, slope,
              kRel * std::abs(intercept) / std::abs(oracle[1].sigma_1 - oracle[0].sigma_1));
  EXPECT_NEAR(r.flow_function_intercept / intercept, 1.0, kRel);
  // The critical point, where the line sigma_c = sigma_1 / ff meets the flow function, and
  // Jenike's b_min = H(theta) sigma_c,crit / (rho_b g) with H = 2 + theta / 60 deg for a cone
  // (Jenike 1964; the chain's "jenike" arch factor). ff itself (the radial stress field) and the
  // bulk density at the critical point are taken from the result: checked elsewhere
  // (tests/tomas/jenike), here the step's arithmetic on them is.
  ASSERT_TRUE(r.flow_factor.has_value());
  ASSERT_TRUE(r.b_min.has_value());
  ASSERT_TRUE(r.sigma_c_crit.has_value());
  const double ff = *r.flow_factor;
  const double sigma_c_crit = intercept / (1 - slope * ff);
  EXPECT_NEAR(*r.sigma_c_crit / sigma_c_crit, 1.0, kRel);
  EXPECT_NEAR(*r.sigma_1_crit / (ff * sigma_c_crit), 1.0, kRel);
  const double theta_deg = r.half_angle * 180 / 3.14159265358979323846;
  const double b_min = (2 + theta_deg / 60) * sigma_c_crit / (r.bulk_density_crit * 9.81);
  EXPECT_NEAR(*r.b_min / b_min, 1.0, kRel) << r.name;
  EXPECT_EQ(r.verdict, "ok") << r.name;
  ASSERT_TRUE(j.contains("b_min_over_b")) << r.name;
  EXPECT_NEAR(j.at("b_min_over_b").get<double>(), b_min / r.outlet_diameter,
              kRel * b_min / r.outlet_diameter);
  // Below the tested stresses: the chain says it extrapolated.
  EXPECT_EQ(r.extrapolated, ff * sigma_c_crit < std::min(oracle[0].sigma_1, oracle[1].sigma_1))
      << r.name;
}

TEST(StudyShearTest, RunsOnTheCaseMaterialAndIsCached) {
  const std::string dir = (fs::temp_directory_path() / "silo_study_shear_test").string();
  fs::remove_all(dir);
  const std::string path =
      WriteStudy(dir, StudyText("[shear_test]\nscene = \"" + kData +
                                "tiny_shear.toml\"\ncases = [\"sticky\", \"free\"]\n"));
  const Study study = ReadStudy(path);
  ASSERT_TRUE(study.shear_test.has_value());
  const StudyResult first = RunStudy(study, dir + "/out", false);
  ASSERT_EQ(first.shear_tests.size(), 2u);
  const ShearTestCaseResult& sticky = first.shear_tests[0];
  EXPECT_EQ(sticky.name, "sticky");
  EXPECT_FALSE(sticky.reused);
  EXPECT_DOUBLE_EQ(sticky.cohesion_energy_density, 2e4);  // the case's k, not the cell file's
  EXPECT_DOUBLE_EQ(first.shear_tests[1].cohesion_energy_density, 0.0);
  EXPECT_NEAR(sticky.half_angle, 20.0 * 3.14159265358979 / 180, 1e-9);  // the case's cone
  EXPECT_DOUBLE_EQ(sticky.outlet_diameter, 6e-3);
  EXPECT_GT(sticky.particle_steps, 0.0);
  EXPECT_FALSE(sticky.warnings.empty());  // I = 1e-2 is above the quasi-static limit: said so
  EXPECT_TRUE(fs::exists(sticky.dir + "/shear_test.toml"));
  EXPECT_TRUE(fs::exists(sticky.dir + "/curves"));
  const auto j = nlohmann::json::parse(ReadFile(dir + "/out/study.json"));
  ASSERT_TRUE(j.contains("shear_tests"));
  ASSERT_EQ(j.at("shear_tests").size(), 2u);
  EXPECT_EQ(j.at("shear_tests")[0].at("name"), "sticky");
  // The Jenike chain refused the points for the reason the oracle finds, or gave its values
  // (in this build's fills of tiny_shear.toml it refuses both cases: the evaluated branch is
  // EvaluatedCaseHasTheJenikeValuesOfItsPoints).
  for (std::size_t i = 0; i < first.shear_tests.size(); ++i)
    ExpectJenikeValuesOf(first.shear_tests[i], j.at("shear_tests")[i]);

  const StudyResult second = RunStudy(study, dir + "/out", false);  // served from the cache
  ASSERT_EQ(second.shear_tests.size(), 2u);
  EXPECT_TRUE(second.shear_tests[0].reused);
  EXPECT_EQ(second.shear_tests[0].dir, sticky.dir);
  EXPECT_EQ(second.shear_tests[0].verdict, sticky.verdict);
  EXPECT_EQ(second.shear_tests[0].b_min, sticky.b_min);
}

// A case whose points the chain accepts (tiny_shear_evaluated.toml, k = 2e4 J/m^3, seed 1): its
// levels, flow function, critical point and b_min are those of the oracle, in the result and in
// study.json. If a change of the DEM kernel moves this fill's pre-shear point above its locus,
// this test fails saying so (ExpectJenikeValuesOf's first branch is then taken, and the ASSERT
// below stops it): choose another seed in the data file.
TEST(StudyShearTest, EvaluatedCaseHasTheJenikeValuesOfItsPoints) {
  const std::string dir = (fs::temp_directory_path() / "silo_study_shear_evaluated").string();
  fs::remove_all(dir);
  const std::string path = WriteStudy(
      dir, "name = \"shear_evaluated\"\nscene = \"" + kData +
               "tiny_cohesive.toml\"\n[[case]]\nname = \"sticky\"\ncohesion_energy_density = "
               "2e4\ndischarge = false\n[shear_test]\nscene = \"" +
               kData + "tiny_shear_evaluated.toml\"\ncases = [\"sticky\"]\n");
  const StudyResult result = RunStudy(ReadStudy(path), dir + "/out", false);
  ASSERT_EQ(result.shear_tests.size(), 1u);
  const ShearTestCaseResult& r = result.shear_tests[0];
  ASSERT_EQ(r.error, "") << "the tiny cell's fill no longer evaluates: pick another seed";
  const auto j = nlohmann::json::parse(ReadFile(dir + "/out/study.json"));
  ExpectJenikeValuesOf(r, j.at("shear_tests")[0]);
  fs::remove_all(dir);
}

TEST(StudyShearTest, BadSectionsNameTheKey) {
  const std::string dir = (fs::temp_directory_path() / "silo_study_shear_bad").string();
  auto message = [&](const std::string& section) {
    try {
      ReadStudy(WriteStudy(dir, StudyText(section)));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string scene = "scene = \"" + kData + "tiny_shear.toml\"\n";
  EXPECT_NE(message("[shear_test]\n" + scene + "cases = [\"nope\"]\n").find("nope"),
            std::string::npos);
  EXPECT_NE(message("[shear_test]\n" + scene + "cases = [\"free\"]\nseeds = [0]\n").find("seeds"),
            std::string::npos);
  EXPECT_NE(message("[shear_test]\n" + scene + "cases = [\"free\"]\narch_factr = \"jenike\"\n")
                .find("arch_factr"),
            std::string::npos);
  EXPECT_NE(
      message("[shear_test]\nscene = \"missing.toml\"\ncases = [\"free\"]\n").find("no such file"),
      std::string::npos);
  EXPECT_NE(message("[shear_test]\n" + scene + "cases = []\n").find("cases"), std::string::npos);
}

}  // namespace
}  // namespace silo::studies
