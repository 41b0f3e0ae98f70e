// Hopper runs on the small shipped scenes (each well under a minute on one core).
#include "silo/hopper/hopper_run.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/hopper/run_fit.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/tomas/beverloo.hpp"
#include "test_paths.hpp"

namespace silo::hopper {
namespace {

using testing::kScenes;
using testing::OutDir;

TEST(HopperRun, FreeFlowingHopperDischargesInsideTheBeverlooBand) {
  const HopperScene scene = ReadScene(kScenes + "small_free_flowing.toml");
  RunOptions options;
  options.out_dir = OutDir("free");
  options.progress = false;
  const RunSummary s = RunHopper(scene, options);
  ASSERT_TRUE(s.completed) << s.end_reason;
  EXPECT_FALSE(s.arched);
  ASSERT_TRUE(s.stationary_found);

  // Band: from Beverloo for a flat-bottomed bin with C = 0.55, k = 1.5 (a hopper always
  // discharges faster than a flat bottom) to Beverloo with C = 0.65, k = 1.4 times the
  // Rose-Tanaka hopper factor for theta = 20 deg, phi_d = 45 deg (the literature ranges of the
  // coefficients; an 8 d outlet is at the small end where Beverloo's fit is least certain).
  // Bulk density at the packing's solid fraction 0.6.
  tomas::BeverlooParameters low;
  low.outlet_diameter = scene.geometry.outlet_diameter;
  low.particle_diameter = scene.particles.diameter_min;
  low.bulk_density = 0.6 * scene.materials[0].density;
  low.discharge_coefficient = 0.55;
  low.shape_coefficient = 1.5;
  tomas::BeverlooParameters high = low;
  high.discharge_coefficient = 0.65;
  high.shape_coefficient = 1.4;
  high.hopper_half_angle = scene.geometry.half_angle;
  EXPECT_GT(s.mass_flow_steady, tomas::BeverlooMassFlow(low));
  EXPECT_LT(s.mass_flow_steady, tomas::BeverlooMassFlow(high));

  // Mass is conserved to the particle: inserted = left in the domain + removed by the sink, and
  // everything that left crossed the outlet plane once.
  const auto j = nlohmann::json::parse(ReadFile(options.out_dir + "/summary.json"));
  EXPECT_NEAR(j["initial_mass"].get<double>(),
              j["removed_mass"].get<double>() + j["remaining_mass"].get<double>(),
              1e-12 * j["initial_mass"].get<double>());
  EXPECT_GE(j["discharged_mass"].get<double>(), j["removed_mass"].get<double>() - 1e-15);
  for (const char* key :
       {"mass_flow_steady", "v_outlet_steady", "outlet_porosity", "t76_measured", "arched",
        "particles", "steps", "wall_time_s", "particle_steps_per_second"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GT(j["derived"]["rayleigh_time"].get<double>(), 0);

  const CsvTable ts = CsvTable::Read(options.out_dir + "/timeseries.csv");
  for (const char* c :
       {"t", "v_outlet", "mass_flow", "discharged_mass", "particles_left", "outlet_solid_fraction"})
    EXPECT_NO_THROW(ts.Column(c)) << c;
  const auto left = ts.ColumnValues("particles_left");
  const auto discharged = ts.ColumnValues("discharged_mass");
  for (std::size_t i = 1; i < left.size(); ++i) {
    EXPECT_LE(left[i], left[i - 1]);
    EXPECT_GE(discharged[i], discharged[i - 1]);
  }
  // Fig. 7: the outlet velocity is highest at the centre and falls towards the rim.
  const CsvTable profile = CsvTable::Read(options.out_dir + "/radial_profile.csv");
  const auto v = profile.ColumnValues("v_axial");
  ASSERT_GE(v.size(), 3u);
  EXPECT_GT(v.front(), v.back());
  EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/fields_t0.0500.csv"));
  EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/particles.pvd"));
  EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/hopper.vtp"));

  // The TOMAS fit of this run (run_fit.hpp, the rule every reader uses) against what the run
  // measured without a model: TOMAS without drag is v = v_st tanh(t / t76), so its t76 is where
  // the curve reaches tanh(1) = 76 % of v_st, which is how t76_measured is read off the series
  // (interpolated between samples), and v_st is the plateau the stationary window averages.
  std::string note;
  RunFitWindow window;
  const auto fit = FitTomasToRun(scene, options.out_dir, &note, &window);
  ASSERT_TRUE(fit.has_value()) << note;
  std::printf(
      "[oracle] t76 measured %.5g s, fitted %.5g s (+- %.2g); v_steady %.5g, v_st %.5g "
      "m/s; r2 %.3f\n",
      s.t76_measured, fit->t76, fit->t76_stderr, s.v_outlet_steady, fit->v_st, fit->r2);
  EXPECT_TRUE(window.stationary);
  // Tolerance of t76: the measured value is where one noisy curve crosses 0.76 v_steady, so the
  // velocity noise (the fit's rms residual, grain-scale fluctuations of the ~10 grains in the
  // outlet zone) moves it by rms / slope, the slope at t76 being v_st sech^2(1) / t76; with the
  // fit's own standard error and half a sample interval (the interpolation), 3 of the combined
  // spread. (Measured: 0.0222 against 0.0196 s, rms 0.0109 m/s: tolerance 0.0095 s, 43 %: one run's
  // crossing is no sharper than its noise.)
  const double slope = fit->v_st / (std::cosh(1.0) * std::cosh(1.0)) / fit->t76;
  const double spread = std::hypot(fit->rms / slope, fit->t76_stderr);
  const double t76_tolerance = 3 * spread + 0.5 * scene.output.timeseries_interval;
  std::printf("[oracle] rms %.3g m/s: t76 tolerance %.3g s\n", fit->rms, t76_tolerance);
  EXPECT_NEAR(fit->t76, s.t76_measured, t76_tolerance);
  // The plateau: the stationary window's mean against the fitted v_st, within 3 standard errors
  // of that mean (rms / sqrt(samples in the window), the samples 2 ms apart taken as independent:
  // the outlet zone renews itself in ~d / v = 5 ms, so this is generous by sqrt(2.5)) plus 1 %.
  const double samples = (s.stationary_end - s.stationary_start) / scene.output.timeseries_interval;
  EXPECT_NEAR(fit->v_st, s.v_outlet_steady,
              3 * fit->rms / std::sqrt(samples) + 0.01 * s.v_outlet_steady);
  // r2 is limited by that noise on the plateau (measured 0.900): 0.8 fails a fit of another shape.
  EXPECT_GT(fit->r2, 0.8);
}

TEST(HopperRun, SettledPackingIsReusedByARunWithTheSameFill) {
  // Two runs of one scene into sibling folders: the second restores the first's settled packing
  // (no settling) and, continuing from the identical state, writes the identical time series.
  HopperScene scene = ReadScene(kScenes + "small_free_flowing.toml");
  scene.discharge.max_time = 0.03;  // a short discharge is enough to compare
  RunOptions first;
  first.out_dir = OutDir("packing");
  first.progress = false;
  const RunSummary settled_here = RunHopper(scene, first);
  RunOptions second = first;
  second.out_dir = std::filesystem::path(first.out_dir).parent_path().string() + "/second";
  const RunSummary reused = RunHopper(scene, second);
  EXPECT_FALSE(settled_here.packing_reused);
  EXPECT_TRUE(reused.packing_reused);  // what `silo dem run` prints in words
  EXPECT_LT(reused.particle_steps, settled_here.particle_steps);  // no settling counted
  const auto a = nlohmann::json::parse(ReadFile(first.out_dir + "/summary.json"));
  const auto b = nlohmann::json::parse(ReadFile(second.out_dir + "/summary.json"));
  EXPECT_FALSE(a["packing_reused"].get<bool>());
  EXPECT_TRUE(b["packing_reused"].get<bool>());
  EXPECT_EQ(a["settle_steps"], b["settle_steps"]);
  EXPECT_EQ(ReadFile(first.out_dir + "/timeseries.csv"),
            ReadFile(second.out_dir + "/timeseries.csv"));
}

TEST(HopperRun, StronglyCohesiveHopperArches) {
  const HopperScene scene = ReadScene(kScenes + "small_cohesive.toml");
  RunOptions options;
  options.out_dir = OutDir("cohesive");
  options.progress = false;
  const RunSummary s = RunHopper(scene, options);
  EXPECT_TRUE(s.arched) << s.end_reason;
  EXPECT_NE(s.end_reason.find("arched at t ="), std::string::npos) << s.end_reason;
  EXPECT_LT(s.discharged_mass, 0.01 * s.initial_mass);
}

}  // namespace
}  // namespace silo::hopper
