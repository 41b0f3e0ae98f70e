// The study of `silo calibrate cohesion` as a library (issue 15: moved out of the command): its
// file and errors, the combination of replicate target curves, and the target built from a curve.
#include "silo/hopper/cohesion_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "silo/core/error.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {
namespace {

namespace fs = std::filesystem;
const std::string kSource = SILO_SOURCE_DIR;

std::string Write(const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "silo_cohesion_calibration_test";
  fs::create_directories(dir);
  const fs::path path = dir / "study.toml";
  std::ofstream(path) << "scene = \"" << kSource << "/studies/scenes/small_free_flowing.toml\"\n"
                      << text;
  return path.string();
}

std::string ErrorOf(const std::string& text) {
  try {
    ReadCohesionCalibrationStudy(Write(text));
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(CohesionCalibrationStudy, ShippedStudyAndItsKeys) {
  const auto s = ReadCohesionCalibrationStudy(kSource + "/studies/calibration/small_cohesion.toml");
  EXPECT_EQ(s.strategy, "both");
  EXPECT_EQ(s.replicates, 3);
  EXPECT_EQ(s.fit.max_runs, 12);  // 36 DEM runs / 3 replicates
  EXPECT_DOUBLE_EQ(s.fit.k_min, 20e3);
  EXPECT_EQ(s.match, std::vector<std::string>{"mass_flow_bulk"});
  EXPECT_TRUE(s.Matches("mass_flow_bulk"));
  EXPECT_FALSE(s.MatchesTomas());
}

TEST(CohesionCalibrationStudy, BadFilesNameTheKeyAndTheRule) {
  const std::string unknown = ErrorOf("match = \"t76,speed\"\n");
  EXPECT_NE(unknown.find("match"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("mass_flow_bulk"), std::string::npos)
      << unknown;  // the names come from the one list
  EXPECT_NE(ErrorOf("max_runs = 6\nreplicates = 2\n").find("max_runs"), std::string::npos);
  EXPECT_NE(ErrorOf("target_porosity = 1.2\n").find("target_porosity"), std::string::npos);
  EXPECT_NE(ErrorOf("bulk_lower = 0.8\n").find("bulk_lower"), std::string::npos);
  EXPECT_NE(ErrorOf("strategy = \"fast\"\n").find("strategy"), std::string::npos);
  EXPECT_NE(ErrorOf("replicate = 2\n").find("replicate"), std::string::npos);  // misspelt
}

TEST(CohesionCalibrationStudy, ReplicatesCombineToTheStandardErrorWithFloors) {
  // Three curves: the standard error of the mean sqrt(var / (n - 1) / n) = sqrt(1 / 3).
  const TargetValue three = CombineReplicates({1, 2, 3}, {0.1, 0.1, 0.1}, 0.02);
  EXPECT_DOUBLE_EQ(three.value, 2.0);
  EXPECT_NEAR(three.sigma, std::sqrt(1.0 / 3.0), 1e-12);
  // One curve: its own error; with none, the relative floor.
  EXPECT_DOUBLE_EQ(CombineReplicates({2}, {0.3}, 0.02).sigma, 0.3);
  EXPECT_DOUBLE_EQ(CombineReplicates({100}, {0.0}, 0.02).sigma, 2.0);
  // Identical curves: the per-curve error / sqrt(n), not zero.
  EXPECT_NEAR(CombineReplicates({5, 5, 5, 5}, {0.4, 0.4, 0.4, 0.4}, 1e-6).sigma, 0.2, 1e-12);
}

TEST(CohesionCalibrationStudy, TargetFromACurveAndGivenValues) {
  const auto s = ReadCohesionCalibrationStudy(Write("match = \"t76,mass_flow\"\n"));
  const HopperScene scene = ReadScene(s.scene_path);
  const std::string curve = kSource + "/tests/data/calibration/synthetic_t76_0.06_bmin_0.002.csv";
  // mass_flow matched but neither given nor measurable from a curve: refused, naming the key.
  try {
    BuildCohesionTarget(s, scene, {curve}, std::nullopt, std::nullopt, nullptr);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--target-mass-flow"), std::string::npos) << e.what();
  }
  std::string json;
  const calibration::CohesionTarget t =
      BuildCohesionTarget(s, scene, {curve}, 0.05, std::nullopt, &json);
  ASSERT_TRUE(t.t76.has_value());
  EXPECT_GT(*t.t76, 0.0);
  EXPECT_GE(t.t76_sigma, 0.02 * *t.t76);  // the relative floor
  ASSERT_TRUE(t.mass_flow.has_value());
  EXPECT_DOUBLE_EQ(*t.mass_flow, 0.05);
  EXPECT_DOUBLE_EQ(t.mass_flow_sigma, 0.02 * 0.05);
  EXPECT_FALSE(t.b_min.has_value());  // not matched
  EXPECT_EQ(t.curves, 1);
  const auto j = nlohmann::json::parse(json);
  EXPECT_TRUE(j.at("mass_flow").at("given").get<bool>());
  EXPECT_EQ(j.at("t76").at("per_curve").size(), 1u);
}

}  // namespace
}  // namespace silo::hopper
