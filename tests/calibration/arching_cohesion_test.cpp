// Calibrating k to an outlet-reduction b_min/b, against a model hopper whose b_min(k) is known:
// b_min = b_floor + c k^3 (the pull-off Bond number grows as k^3, models.md section 8).
#include "silo/calibration/arching_cohesion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "silo/calibration/tomas_fit.hpp"

namespace silo::calibration {
namespace {

struct ModelHopper {
  double floor = 0.2, c = 0.53 / 8e15;  // b_min/b = 0.2 + c k^3: 0.73 at k = 2e5 J/m^3
  int runs = 0;
  double BminOverB(double k) const { return floor + c * k * k * k; }
  double KFor(double f) const { return std::cbrt((f - floor) / c); }
  std::vector<bool> operator()(const std::vector<std::pair<double, double>>& batch) {
    std::vector<bool> out;
    for (const auto& [k, f] : batch) {
      ++runs;
      out.push_back(BminOverB(k) >= f);  // arches at outlet f b
    }
    return out;
  }
};

TEST(ArchingCohesion, RecoversTheKOfTheTargetWithinItsInterval) {
  ModelHopper hopper;
  ArchingTarget target{0.73, 0.03};
  ArchingCohesionOptions o;
  o.k_min = 2e4;
  o.k_max = 1e6;
  o.search.rounds = 6;
  const ArchingCohesionResult r = CalibrateCohesionToArching(target, o, std::ref(hopper));
  const double k_true = hopper.KFor(0.73);
  EXPECT_NEAR(k_true, 2e5, 1.0);
  // The estimate lies in the bracket of the target outlet, whose ratio is (k_max/k_min)^(1/64).
  const auto& at = r.thresholds[1].bracket;
  EXPECT_LE(at.low, k_true);
  EXPECT_GE(at.high, k_true);
  EXPECT_NEAR(std::log(at.high / at.low), std::log(50.0) / 64.0, 1e-9);
  EXPECT_NEAR(r.k, k_true, 0.04 * k_true);
  // The interval holds every k whose b_min/b is within the target +- halfwidth.
  EXPECT_LE(r.k_low, hopper.KFor(0.70));
  EXPECT_GE(r.k_high, hopper.KFor(0.76));
  EXPECT_GT(r.k_low, 0.8 * hopper.KFor(0.70));
  EXPECT_LT(r.k_high, 1.2 * hopper.KFor(0.76));
  EXPECT_FALSE(r.interval_reaches_range_end);
  EXPECT_EQ(r.dem_runs, hopper.runs);
  EXPECT_EQ(r.dem_runs,
            6 + 3 * 6);  // both ends at three outlets, then one point per threshold and round
  EXPECT_EQ(r.non_monotone, 0);
}

TEST(ArchingCohesion, WithoutHalfwidthOnlyTheTargetOutletIsSearched) {
  ModelHopper hopper;
  ArchingCohesionOptions o;
  o.k_min = 1e4;
  o.k_max = 1e6;
  o.search.rounds = 4;
  const ArchingCohesionResult r =
      CalibrateCohesionToArching(ArchingTarget{0.5, 0.0}, o, std::ref(hopper));
  ASSERT_EQ(r.thresholds.size(), 1u);
  EXPECT_LE(r.k_low, hopper.KFor(0.5));
  EXPECT_GE(r.k_high, hopper.KFor(0.5));
  EXPECT_EQ(r.dem_runs, 2 + 4);
}

TEST(ArchingCohesion, ATargetBelowTheGeometricFloorIsNotIdentifiable) {
  // b_min/b = 0.1 lies below the floor 0.2: the outlet 0.1 b arches at every k.
  ModelHopper hopper;
  ArchingCohesionOptions o;
  o.k_min = 1e3;
  o.k_max = 1e6;
  try {
    CalibrateCohesionToArching(ArchingTarget{0.1, 0.0}, o, std::ref(hopper));
    FAIL() << "expected CalibrationError";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("arches already at k_min"), std::string::npos) << e.what();
  }
}

TEST(ArchingCohesion, RejectsInvalidTargetsAndRanges) {
  ModelHopper hopper;
  ArchingCohesionOptions o;
  EXPECT_THROW(CalibrateCohesionToArching(ArchingTarget{1.2, 0.0}, o, std::ref(hopper)),
               CalibrationError);
  EXPECT_THROW(CalibrateCohesionToArching(ArchingTarget{0.73, 0.3}, o, std::ref(hopper)),
               CalibrationError);
  o.k_max = o.k_min;
  EXPECT_THROW(CalibrateCohesionToArching(ArchingTarget{0.73, 0.0}, o, std::ref(hopper)),
               CalibrationError);
  EXPECT_TRUE(ArchingCohesionOptions{}.IsValid(nullptr));
  EXPECT_TRUE(ArchingTarget{}.IsValid(nullptr));
}

}  // namespace
}  // namespace silo::calibration
