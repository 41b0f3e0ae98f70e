// End to end on real DEM runs of a tiny cohesive hopper (tests/data/hopper/tiny_cohesive.toml,
// ~300 spheres per run, about a second each): a known k gives a b_min bracket by the study's
// outlet reduction; the calibration target "b_min by outlet reduction" with that bracket as its
// target recovers an interval of k that holds the known k. This holds by construction only if
// the DEM's arching is monotone in k at a fixed fill, which is what the test checks.
#include "silo/hopper/arching_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "silo/hopper/scene_io.hpp"
#include "silo/studies/study.hpp"

namespace silo::hopper {
namespace {

using namespace silo::studies;  // the study that drives these runs

const std::string kScene = std::string(SILO_TEST_DATA_DIR) + "/hopper/tiny_cohesive.toml";

TEST(ArchingCalibration, KnownKGivesABracketWhoseCalibrationRecoversIt) {
  const double k_true = 6e4;  // J/m^3: b_min between 3 and 6 mm for this hopper (measured)
  const auto root = std::filesystem::temp_directory_path() / "silo_arching_calibration_test";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  const std::string study_path = (root / "tiny.toml").string();
  std::ofstream(study_path)
      << "name = \"tiny\"\nscene = \"" << kScene << "\"\njobs = 2\n"
      << "[[case]]\nname = \"known\"\ncohesion_energy_density = " << k_true
      << "\ndischarge = false\n[bmin]\ncases = [\"known\"]\nlower_fraction = 0.5\n"
      << "iterations = 2\nscale = \"log\"\nfill_height_factor = 1.5\n"
      << "no_flow_hold = 0.03\nmax_time = 0.08\n";
  const Study study = ReadStudy(study_path);
  const std::string out = (root / "study").string();
  const StudyResult reduction = RunStudy(study, out, false);
  ASSERT_EQ(reduction.bmin.size(), 1u);
  const BminResult& b = reduction.bmin[0];
  ASSERT_GT(b.arches_at, 0.0) << b.note;
  ASSERT_LT(b.flows_at, b.outlet_diameter + 1e-15) << b.note;
  ASSERT_LT(b.arches_at, b.flows_at) << b.note;

  // The bracket as the target: b_min/b at its geometric middle, +- half its width.
  ArchingCalibrationStudy cal;
  cal.scene = ReadScene(kScene);
  cal.scene_path = kScene;
  cal.target.b_min_over_b = std::sqrt(b.arches_at * b.flows_at) / b.outlet_diameter;
  cal.target.halfwidth = 0.5 * (b.flows_at - b.arches_at) / b.outlet_diameter;
  cal.fit.k_min = k_true / 3;
  cal.fit.k_max = k_true * 2;  // above ~2e5 J/m^3 the 5 MPa contacts exceed 10 % overlap
  cal.fit.search.rounds = 2;
  cal.reduction = *study.bmin;
  cal.jobs = 2;
  const calibration::ArchingCohesionResult r =
      CalibrateCohesionByOutletReduction(cal, out + "/runs", 1, false);
  EXPECT_LE(r.k_low, k_true) << r.note;
  EXPECT_GE(r.k_high, k_true) << r.note;
  EXPECT_GT(r.k, r.k_low);
  EXPECT_LT(r.k, r.k_high);
  EXPECT_FALSE(r.interval_reaches_range_end) << r.note;
  EXPECT_EQ(r.dem_runs, 6 + 3 * 2);
  EXPECT_EQ(r.non_monotone, 0) << r.note;
}

}  // namespace
}  // namespace silo::hopper
