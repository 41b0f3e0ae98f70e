// The engine-independent measurement of a discharge (discharge_measurement.hpp) on synthetic
// particle arrays whose outlet velocity follows a known curve: the steady velocity and t76 are
// the curve's, the end conditions fire where the scene says, and the state saved in a checkpoint
// file and read back measures the rest of the curve as the measurement that never stopped.
#include "silo/hopper/discharge_measurement.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "run_checkpoint.hpp"  // private to the run (hopper/src): the checkpoint sections
#include "silo/core/checkpoint_file.hpp"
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

// The measurement's state goes through a checkpoint file on disk as a run's does (SaveRunState,
// CheckpointFile::Write and Read, ReadRunState: run_checkpoint.hpp), halfway through the curve;
// the restored measurement then takes the second half's samples. Its series and its results must
// be those of the measurement that never stopped, bit for bit: a checkpoint stores doubles as
// they are, so any difference is a lost or altered value.
TEST(DischargeMeasurement, RestoredStateMeasuresTheSame) {
  const HopperScene scene = ReadScene(kScenes + "small_free_flowing.toml");
  const std::string dir = OutDir("measurement_restore");
  std::filesystem::create_directories(dir);
  const double t_half = 0.15, t_end = 0.3;
  const DischargeMeasurement whole = Measured(scene, dir, t_end);
  const DischargeMeasurement first_half = Measured(scene, dir, t_half);

  RunState state;
  state.phase = 1;  // discharging: a checkpoint that holds samples
  state.settled = true;
  CheckpointFile saved;
  SaveRunState(saved, scene, state, first_half);
  const std::string path = dir + "/checkpoint.bin";
  saved.Write(path);
  RunCheckpointLimits limits;
  limits.field_count = scene.output.field_times.size();
  limits.profile_bins = int(first_half.series().profile_sum.size() /
                            std::max<std::size_t>(1, first_half.series().size()));
  limits.next_particle_id = 10;  // ZoneParticles' ids are 0-9
  limits.time = t_half;
  const CheckpointFile read = CheckpointFile::Read(path);
  CheckCheckpointScene(read, path, scene);
  const RestoredRun restored = ReadRunState(read, path, limits);

  DischargeMeasurement resumed(scene, 10, kInterval, dir);
  resumed.Restore(restored.series, restored.crossed, restored.above, restored.crossed_mass,
                  restored.below_since, restored.arched, restored.state.outputs);
  const double h = resumed.zone().height, r = resumed.zone().outlet_radius;
  // The same sample times as Measured's loop (t += kInterval from kInterval), so that the two
  // series meet sample for sample.
  double t = kInterval;
  for (; t <= t_half + 1e-12; t += kInterval) {
  }
  for (; t <= t_end + 1e-12; t += kInterval)
    resumed.Sample(t, analysis::ViewOfArrays(ZoneParticles(h, r, kSteady * std::tanh(t / kT76))));

  ASSERT_EQ(resumed.series().size(), whole.series().size());
  EXPECT_EQ(resumed.series().t, whole.series().t);
  EXPECT_EQ(resumed.series().v_outlet, whole.series().v_outlet);
  EXPECT_EQ(resumed.series().discharged, whole.series().discharged);
  EXPECT_EQ(resumed.series().profile_sum, whole.series().profile_sum);
  EXPECT_EQ(resumed.series().profile_n, whole.series().profile_n);
  RunSummary rw, rr;
  EXPECT_EQ(whole.Finish(rw), resumed.Finish(rr));
  ASSERT_TRUE(rw.stationary_found);
  EXPECT_EQ(rr.v_outlet_steady, rw.v_outlet_steady);
  EXPECT_EQ(rr.t76_measured, rw.t76_measured);
  EXPECT_EQ(rr.discharged_mass, rw.discharged_mass);
  EXPECT_EQ(rr.stationary_start, rw.stationary_start);
  EXPECT_EQ(rr.stationary_end, rw.stationary_end);
}

}  // namespace
}  // namespace silo::hopper
