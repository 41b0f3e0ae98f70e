#include "silo/calibration/outflow_curve.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "silo/core/error.hpp"
#include "temp_file.hpp"

namespace silo::calibration {
namespace {

using testing::Write;

TEST(OutflowCurve, ReadsDemTimeseriesColumnsAndWindow) {
  const std::string path =
      Write("silo_curve_a.csv", "t,v_outlet,mass_flow\n0,0,0\n0.1,0.2,1\n0.2,0.3,1\n");
  CurveColumns c;
  c.t_max = 0.15;
  const OutflowCurveData d = ReadOutflowCurve(path, c);
  ASSERT_EQ(d.t.size(), 2u);
  EXPECT_DOUBLE_EQ(d.v[1], 0.2);
}

TEST(OutflowCurve, ConvertsStatedUnits) {
  const std::string path = Write("silo_curve_b.csv", "time,vel\nms,mm/s\n100,250\n");
  CurveColumns c;
  c.time_column = "time";
  c.velocity_column = "vel";
  const OutflowCurveData d = ReadOutflowCurve(path, c);
  EXPECT_DOUBLE_EQ(d.t[0], 0.1);
  EXPECT_DOUBLE_EQ(d.v[0], 0.25);
}

TEST(OutflowCurve, RejectsUnknownUnitsNaNMissingColumnsAndDisorder) {
  CurveColumns c;
  c.time_column = "time";
  c.velocity_column = "vel";
  EXPECT_THROW(ReadOutflowCurve(Write("silo_curve_c.csv", "time,vel\nh,m/s\n1,2\n"), c),
               InputError);
  EXPECT_THROW(ReadOutflowCurve(Write("silo_curve_d.csv", "time,vel\n0,1\n1,nan\n"), c),
               InputError);
  EXPECT_THROW(ReadOutflowCurve(Write("silo_curve_e.csv", "t,v\n0,1\n"), c), InputError);
  try {
    ReadOutflowCurve(Write("silo_curve_f.csv", "time,vel\n0,1\n0.2,1\n0.1,1\n"), c);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 4);
  }
}

TEST(OutflowCurve, NoiseEstimateIgnoresTheSmoothTrend) {
  // A tanh curve plus Gaussian noise of 0.01, 2000 points: the estimator's own scatter is 3 %
  // (simulated), so 10 % is a 3-sigma band.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g(0.0, 0.01);
  std::vector<double> v;
  for (int i = 0; i < 2000; ++i) v.push_back(0.5 * std::tanh(i / 200.0) + g(rng));
  EXPECT_NEAR(EstimateNoise(v), 0.01, 0.001);
}

}  // namespace
}  // namespace silo::calibration
