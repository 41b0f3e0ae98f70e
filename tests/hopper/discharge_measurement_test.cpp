// The engine-independent measurement of a discharge (discharge_measurement.hpp) on synthetic
// particle arrays whose outlet velocity follows a known curve: the steady velocity and t76 are
// the curve's, the end conditions fire where the scene says, and the checkpointed state restores
// to the same measurement.
#include "silo/hopper/discharge_measurement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "silo/hopper/scene_io.hpp"
#include "test_paths.hpp"

namespace silo::hopper {
namespace {

using testing::kScenes;
using testing::OutDir;

// Ten particles at rest in the outlet zone's middle moving down at v [m/s]: the zone's mean
// downward velocity is v exactly.
struct ZoneParticles {
  std::vector<double> x, y, z, vx, vy, vz, radius, mass, wx, wy, wz;
  std::vector<std::uint32_t> id;
  ZoneParticles(double zone_height, double radius_m, double v) {
    for (int i = 0; i < 10; ++i) {
      x.push_back(0.1 * radius_m * (i - 5));
      y.push_back(0.0);
      z.push_back(0.5 * zone_height);
      vx.push_back(0.0);
      vy.push_back(0.0);
      vz.push_back(-v);
      radius.push_back(1e-4);
      mass.push_back(1e-8);
      wx.push_back(0.0);
      wy.push_back(0.0);
      wz.push_back(0.0);
      id.push_back(std::uint32_t(i));
    }
  }
};

// v(t) = v_st tanh(t / T): the TOMAS closed form without drag reaches tanh(1) = 76 % of v_st at
// t76 = T.
constexpr double kSteady = 0.3, kT76 = 0.05, kInterval = 2e-3;

DischargeMeasurement Measured(const HopperScene& scene, const std::string& dir, double t_end) {
  DischargeMeasurement m(scene, 10, kInterval, dir);
  const double h = m.zone().height, r = m.zone().outlet_radius;
  m.Open(analysis::ViewOfArrays(ZoneParticles(h, r, 0.0)));
  for (double t = kInterval; t <= t_end + 1e-12; t += kInterval)
    m.Sample(t, analysis::ViewOfArrays(ZoneParticles(h, r, kSteady * std::tanh(t / kT76))));
  return m;
}

TEST(DischargeMeasurement, SteadyVelocityAndT76AreTheCurves) {
  const HopperScene scene = ReadScene(kScenes + "small_free_flowing.toml");
  const std::string dir = OutDir("measurement");
  std::filesystem::create_directories(dir);
  const DischargeMeasurement m = Measured(scene, dir, 0.5);
  EXPECT_EQ(m.series().size(), 250u);
  EXPECT_DOUBLE_EQ(m.series().v_outlet[0], kSteady * std::tanh(kInterval / kT76));
  RunSummary out;
  EXPECT_EQ(m.Finish(out), "");
  ASSERT_TRUE(out.stationary_found);
  EXPECT_FALSE(out.arched);
  // The window is where the smoothed velocity stays within 10 % of its mean: mostly the plateau,
  // with the end of the ramp, so its mean lies a little below v_st.
  EXPECT_LT(out.v_outlet_steady, kSteady);
  EXPECT_GT(out.v_outlet_steady, 0.99 * kSteady);
  // t76 is where v reaches tanh(1) of that mean: on the curve, T atanh(tanh(1) v_steady / v_st);
  // linear interpolation between samples 2 ms apart on tanh is within 1e-4 s of it.
  EXPECT_NEAR(out.t76_measured, kT76 * std::atanh(std::tanh(1.0) * out.v_outlet_steady / kSteady),
              1e-4);
  EXPECT_TRUE(std::filesystem::exists(dir + "/radial_profile.csv"));
}

TEST(DischargeMeasurement, EndConditionsFireWhereTheSceneSays) {
  HopperScene scene = ReadScene(kScenes + "small_free_flowing.toml");
  scene.discharge.empty_fraction = 0.5;  // of the 10 particles: fewer than 5 left is empty
  const std::string dir = OutDir("measurement_end");
  std::filesystem::create_directories(dir);
  const DischargeMeasurement m = Measured(scene, dir, 0.01);
  EXPECT_EQ(m.EndCondition(0.01, 10), "");
  EXPECT_EQ(m.EndCondition(scene.discharge.max_time, 10), "max_time reached");
  EXPECT_EQ(m.EndCondition(0.01, 0), "hopper empty");
  EXPECT_EQ(m.EndCondition(0.01, 1), "hopper empty (below empty_fraction)");
}

TEST(DischargeMeasurement, RestoredStateMeasuresTheSame) {
  const HopperScene scene = ReadScene(kScenes + "small_free_flowing.toml");
  const std::string dir = OutDir("measurement_restore");
  std::filesystem::create_directories(dir);
  const DischargeMeasurement a = Measured(scene, dir, 0.3);
  DischargeMeasurement b(scene, 10, kInterval, dir);
  const auto below = a.no_flow().below_since();
  b.Restore(a.series(), a.counter().CrossedIds(), a.counter().AboveIds(), a.counter().total_mass(),
            below, a.no_flow().arched(), OutputSchedule{});
  RunSummary ra, rb;
  EXPECT_EQ(a.Finish(ra), b.Finish(rb));
  EXPECT_EQ(ra.v_outlet_steady, rb.v_outlet_steady);
  EXPECT_EQ(ra.t76_measured, rb.t76_measured);
  EXPECT_EQ(ra.discharged_mass, rb.discharged_mass);
}

}  // namespace
}  // namespace silo::hopper
