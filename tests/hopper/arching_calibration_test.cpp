// End to end on real DEM runs of a tiny cohesive hopper (tests/data/hopper/tiny_cohesive.toml,
// ~300 spheres per run, about a second each): a known k gives a b_min bracket by the study's
// outlet reduction; the calibration target "b_min by outlet reduction" with that bracket as its
// target recovers an interval of k that holds the known k. With the bracket made by the same scene
// and seed this holds by construction if the DEM's arching is monotone in k at a fixed fill, so
// the test also checks that the interval is narrow (the calibration located k, not just returned
// its range) and that a target made by another fill (seed offset 2) is met by the same k.
#include "silo/hopper/arching_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <utility>

#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/outlet_reduction.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/studies/study.hpp"

namespace silo::hopper {
namespace {

using namespace silo::studies;  // the study that drives these runs

const std::string kScene = std::string(SILO_TEST_DATA_DIR) + "/hopper/tiny_cohesive.toml";

// The outlet reduction of the known k by a study with `extra` study keys; its bracket.
BminResult ReduceKnownK(const std::filesystem::path& root, const std::string& name, double k,
                        const std::string& extra, Study* study) {
  const std::string study_path = (root / (name + ".toml")).string();
  std::ofstream(study_path)
      << "name = \"" << name << "\"\nscene = \"" << kScene << "\"\njobs = 2\n"
      << extra << "[[case]]\nname = \"known\"\ncohesion_energy_density = " << k
      << "\ndischarge = false\n[bmin]\ncases = [\"known\"]\nlower_fraction = 0.5\n"
      << "iterations = 2\nscale = \"log\"\nfill_height_factor = 1.5\n"
      << "no_flow_hold = 0.03\nmax_time = 0.08\n";
  *study = ReadStudy(study_path);
  const StudyResult reduction = RunStudy(*study, (root / name).string(), false);
  EXPECT_EQ(reduction.bmin.size(), 1u);
  return reduction.bmin.at(0);
}

// The calibration of k on the scene's own fill against the bracket `b` as its target: b_min/b
// at the bracket's geometric middle, +- half its width.
calibration::ArchingCohesionResult CalibrateTo(const BminResult& b, const Study& study, double k,
                                               const std::string& runs) {
  ArchingCalibrationStudy cal;
  cal.scene = ReadScene(kScene);
  cal.scene_path = kScene;
  cal.target.b_min_over_b = std::sqrt(b.arches_at * b.flows_at) / b.outlet_diameter;
  cal.target.halfwidth = 0.5 * (b.flows_at - b.arches_at) / b.outlet_diameter;
  cal.fit.k_min = k / 3;
  cal.fit.k_max = k * 2;  // above ~2e5 J/m^3 the 5 MPa contacts exceed 10 % overlap
  cal.fit.search.rounds = 2;
  cal.reduction = *study.bmin;
  cal.jobs = 2;
  return CalibrateCohesionByOutletReduction(cal, runs, 1, false);
}

// The calibration located k rather than returning its range: each threshold (the k at which the
// target's outlets f - h, f, f + h start to arch) was bracketed, and its bracket narrowed by the
// two rounds of bisection in ln k to a quarter of the range's, (k_max / k_min)^(1/4) = 6^(1/4)
// (1e-9: rounding of the geometric midpoints); the interval is the outer ends of the outer
// thresholds' brackets (arching_cohesion.hpp), narrower than the range [k / 3, 2 k]. (Measured:
// thresholds in the first and third quarters, 6^(3/4); a fill of a slightly different outlet
// gave all three in one quarter.)
void ExpectNarrow(const calibration::ArchingCohesionResult& r, double k) {
  ASSERT_EQ(r.thresholds.size(), 3u);
  for (const calibration::ArchingThreshold& t : r.thresholds) {
    EXPECT_TRUE(t.bracketed) << t.note;
    EXPECT_LE(t.bracket.high / t.bracket.low, std::pow(6.0, 0.25) * (1 + 1e-9))
        << "outlet " << t.outlet_fraction << " b: " << t.bracket.low << " " << t.bracket.high;
  }
  EXPECT_DOUBLE_EQ(r.k_low, r.thresholds.front().bracket.low);
  EXPECT_DOUBLE_EQ(r.k_high, r.thresholds.back().bracket.high);
  EXPECT_LT(r.k_high / r.k_low, 6.0 * (1 - 1e-6)) << r.k_low << " " << r.k_high << " " << k;
}

TEST(ArchingCalibration, KnownKGivesABracketWhoseCalibrationRecoversIt) {
  const double k_true = 6e4;  // J/m^3: b_min between 3 and 6 mm for this hopper (measured)
  const auto root = std::filesystem::temp_directory_path() / "silo_arching_calibration_test";
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  Study study;
  const BminResult b = ReduceKnownK(root, "study", k_true, "", &study);
  ASSERT_GT(b.arches_at, 0.0) << b.note;
  ASSERT_LT(b.flows_at, b.outlet_diameter + 1e-15) << b.note;
  ASSERT_LT(b.arches_at, b.flows_at) << b.note;
  // The bracket against runs made here directly (RunHopper on the reduction's scene at each end,
  // not the study's pool and cache), read by the fraction rule (outlet_reduction.hpp): the
  // largest arching outlet arches and the smallest flowing one flows.
  for (const auto& [outlet, should_arch] : {std::pair{b.arches_at, true}, {b.flows_at, false}}) {
    RunOptions o;
    o.out_dir = (root / ("direct_" + std::to_string(outlet))).string();
    o.progress = false;
    const RunSummary d = RunHopper(
        OutletReductionScene(ApplyCase(study.base, study.cases[0]), outlet, *study.bmin), o);
    EXPECT_EQ(d.arched || d.discharged_mass < 0.1 * d.initial_mass, should_arch)
        << "outlet " << outlet << ": " << d.end_reason;
  }

  const std::string out = (root / "study").string();
  const calibration::ArchingCohesionResult r = CalibrateTo(b, study, k_true, out + "/runs");
  EXPECT_LE(r.k_low, k_true) << r.note;
  EXPECT_GE(r.k_high, k_true) << r.note;
  EXPECT_GT(r.k, r.k_low);
  EXPECT_LT(r.k, r.k_high);
  EXPECT_FALSE(r.interval_reaches_range_end) << r.note;
  EXPECT_EQ(r.dem_runs, 6 + 3 * 2);
  EXPECT_EQ(r.non_monotone, 0) << r.note;
  ExpectNarrow(r, k_true);

  // A target made by another fill (seed offset 2: fill seed 5 against the scene's 3; measured
  // bracket 0.595-0.707 b against 0.500-0.595 b): containment is then not by construction, it
  // holds when the seed scatter of b_min is below the calibration's resolution in k, as here.
  Study other_study;
  const BminResult other =
      ReduceKnownK(root, "other_fill", k_true, "seed_offset = 2\n", &other_study);
  ASSERT_LT(other.arches_at, other.flows_at) << other.note;
  RecordProperty("other_fill_bracket",
                 std::to_string(other.bracket_low) + " " + std::to_string(other.bracket_high));
  const calibration::ArchingCohesionResult o = CalibrateTo(other, study, k_true, out + "/runs");
  EXPECT_LE(o.k_low, k_true) << o.note;
  EXPECT_GE(o.k_high, k_true) << o.note;
  EXPECT_FALSE(o.interval_reaches_range_end) << o.note;
  ExpectNarrow(o, k_true);
}

}  // namespace
}  // namespace silo::hopper
