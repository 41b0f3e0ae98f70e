// The study's shear-test step (hopper/study_shear_test.hpp) on a tiny, fast cell: the test runs on
// the case's own material, is evaluated by the Jenike chain for the case's cone, lands in
// study.json beside the outlet reduction, and a rerun is served from the cache.
#include <gtest/gtest.h>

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
  // The Jenike chain either evaluated it or said why not; either way the levels are there.
  for (const auto& r : first.shear_tests) {
    if (r.error.empty()) {
      EXPECT_FALSE(r.verdict.empty());
      EXPECT_EQ(r.levels.size(), 2u);
      EXPECT_EQ(r.wall.size(), 1u);
      ASSERT_TRUE(r.phi_x.has_value());
      EXPECT_GT(*r.phi_x, 0.0);
    }
  }
  EXPECT_TRUE(fs::exists(sticky.dir + "/shear_test.toml"));
  EXPECT_TRUE(fs::exists(sticky.dir + "/curves"));
  const auto j = nlohmann::json::parse(ReadFile(dir + "/out/study.json"));
  ASSERT_TRUE(j.contains("shear_tests"));
  ASSERT_EQ(j.at("shear_tests").size(), 2u);
  EXPECT_EQ(j.at("shear_tests")[0].at("name"), "sticky");
  EXPECT_TRUE(j.at("shear_tests")[0].contains("b_min_over_b") ||
              j.at("shear_tests")[0].contains("jenike_error"));

  const StudyResult second = RunStudy(study, dir + "/out", false);  // served from the cache
  ASSERT_EQ(second.shear_tests.size(), 2u);
  EXPECT_TRUE(second.shear_tests[0].reused);
  EXPECT_EQ(second.shear_tests[0].dir, sticky.dir);
  EXPECT_EQ(second.shear_tests[0].verdict, sticky.verdict);
  EXPECT_EQ(second.shear_tests[0].b_min, sticky.b_min);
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
