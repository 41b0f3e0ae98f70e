// The bulk discharge rate: the least-squares slope of the discharged mass over 20-70 % of it.
#include "silo/calibration/discharge_rate.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/error.hpp"
#include "temp_file.hpp"

namespace silo::calibration {
namespace {

using testing::Write;

// A discharge that starts after 20 ms, runs at 5 g/s and stops at 1 g (hopper empty).
// `monotone` keeps the running maximum, as a cumulative mass is; the coverage test uses raw
// independent noise, the assumption of the regression standard error.
DischargeCurve Ramp(double noise_sd, std::uint64_t seed, bool monotone = true) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sd);
  DischargeCurve c;
  c.source = "ramp";
  double previous = 0;
  for (int i = 0; i <= 300; ++i) {
    const double t = 1e-3 * i;
    const double m = std::clamp(5e-3 * (t - 0.02), 0.0, 1e-3);
    const double noisy = m + (m > 0 && m < 1e-3 ? noise(rng) : 0.0);
    previous = monotone ? std::max(previous, noisy) : noisy;
    c.t.push_back(t);
    c.mass.push_back(previous);
  }
  return c;
}

TEST(DischargeRate, RecoversTheSlopeOfALinearDischarge) {
  const BulkRate r = BulkMassFlow(Ramp(0.0, 1));
  EXPECT_NEAR(r.rate, 5e-3, 1e-12);  // exact data: only rounding
  EXPECT_NEAR(r.final_mass, 1e-3, 1e-15);
  // 20 % of 1 g is reached at t = 0.06 s, 70 % at 0.16 s: samples 60..160 ms.
  // (The boundary samples may fall either side by rounding.)
  EXPECT_NEAR(r.t_begin, 0.06, 1.5e-3);
  EXPECT_NEAR(r.t_end, 0.16, 1.5e-3);
  EXPECT_NEAR(r.points, 101, 2);
}

TEST(DischargeRate, StandardErrorCoversTheTrueRate) {
  // Over seeded replicates with independent mass noise (0.5 % of the fill) the slope lands within
  // two regression standard errors of 5 g/s in about 95 % of the cases (accepted: >= 90 % of
  // 200, the binomial spread is 1.5 %). The error covers within-run noise only: the scatter
  // between runs with different fills is larger and is measured by replicates.
  int inside = 0;
  const int trials = 200;
  for (int s = 0; s < trials; ++s) {
    const BulkRate r = BulkMassFlow(Ramp(5e-6, 100 + s, false));
    ASSERT_GT(r.standard_error, 0.0);
    inside += std::abs(r.rate - 5e-3) < 2 * r.standard_error ? 1 : 0;
  }
  EXPECT_GE(inside, 0.90 * trials) << inside << " of " << trials;
}

TEST(DischargeRate, ReadsTimeseriesColumnsAndUnits) {
  const std::string path =
      Write("silo_discharge_a.csv", "t,discharged_mass\nms,g\n0,0\n10,0.05\n20,0.1\n");
  const DischargeCurve c = ReadDischargeCurve(path);
  ASSERT_EQ(c.t.size(), 3u);
  EXPECT_DOUBLE_EQ(c.t[2], 0.02);
  EXPECT_DOUBLE_EQ(c.mass[2], 1e-4);
}

TEST(DischargeRate, RejectsBadFilesAndDegenerateCurves) {
  const std::string decreasing =
      Write("silo_discharge_b.csv", "t,discharged_mass\n0,0\n0.1,2e-4\n0.2,1e-4\n");
  try {
    ReadDischargeCurve(decreasing);
    FAIL() << "a decreasing cumulative mass was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":4"), std::string::npos) << e.what();  // file:line
    EXPECT_NE(std::string(e.what()).find("must not decrease"), std::string::npos) << e.what();
  }
  const std::string no_column = Write("silo_discharge_c.csv", "t,v_outlet\n0,0\n");
  EXPECT_THROW(ReadDischargeCurve(no_column), InputError);
  const std::string bad_unit = Write("silo_discharge_d.csv", "t,discharged_mass\ns,lb\n0,0\n");
  EXPECT_THROW(ReadDischargeCurve(bad_unit), InputError);

  DischargeCurve nothing{"flat", {0, 0.1, 0.2, 0.3, 0.4}, {0, 0, 0, 0, 0}};
  EXPECT_THROW(BulkMassFlow(nothing), CalibrationError);  // arched from the start: no rate
  DischargeCurve coarse{"coarse", {0, 0.1, 0.2}, {0, 5e-4, 1e-3}};
  EXPECT_THROW(BulkMassFlow(coarse), CalibrationError);  // one sample in the window
  EXPECT_THROW(BulkMassFlow(Ramp(0, 1), 0.7, 0.2), InvalidParameters);
}

}  // namespace
}  // namespace silo::calibration
