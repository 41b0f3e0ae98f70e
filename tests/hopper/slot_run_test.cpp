// The plane-flow slot hopper (studies/scenes/small_slot.toml, periodic depth): a discharge run
// (steady, mass conserved to the particle, flow per depth inside the plane-flow Beverloo band),
// its outputs, and the mapping of the scene to TOMAS' wedge.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "silo/core/atomic_file.hpp"
#include "silo/core/constants.hpp"
#include "silo/core/csv.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/hopper/scene_variants.hpp"
#include "test_paths.hpp"

namespace silo::hopper {
namespace {

using testing::kScenes;
using testing::OutDir;

// Plane-flow Beverloo: W / L = C rho_b sqrt(g) (b - k d)^(3/2) [kg/(m s)] for a slot of width b
// and length L (here the periodic depth: a slice of an infinitely long slot, no end walls).
double PlaneBeverloo(double c, double k, double bulk_density, double b, double d) {
  return c * bulk_density * std::sqrt(kStandardGravity) * std::pow(b - k * d, 1.5);
}

TEST(SlotRun, SlotHopperDischargesInsideThePlaneFlowBeverlooBand) {
  const HopperScene scene = ReadScene(kScenes + "small_slot.toml");
  ASSERT_TRUE(scene.geometry.IsSlot());
  RunOptions options;
  options.out_dir = OutDir("slot");
  options.progress = false;
  const RunSummary s = RunHopper(scene, options);
  ASSERT_TRUE(s.completed) << s.end_reason;
  EXPECT_FALSE(s.arched);
  ASSERT_TRUE(
      s.stationary_found);  // a steady stretch of >= 10 samples and a fifth of the discharge

  // Band. The slot form of Beverloo's correlation has the exponent 3/2 and C ~ 1.0 for a
  // flat-bottomed slot (Nedderman, Statics and Kinematics of Granular Materials, 1992, ch. 10,
  // quotes W = 1.03 rho_b sqrt(g) L (b - k d)^(3/2); the free-fall-arch argument gives C ~ 1
  // too: an arch of span b falls b/2, v ~ sqrt(g b)). Literature k for spheres lies between ~1
  // and ~2 (the empty annulus of Brown & Richards, a particle diameter or two at the edges).
  //   lower: flat-bottomed slot (converging walls only speed the flow up), C = 0.95, k = 2,
  //          rho_b = 0.58 rho_p (loose random packing);
  //   upper: C = 1.03 times the Rose-Tanaka hopper factor (tan(theta) tan(phi_d))^(-0.35) for
  //          theta = 20 deg, phi_d = 45 deg (= 1.42; its use for plane flow is an upper estimate),
  //          k = 1, rho_b = 0.62 rho_p.
  // A 7 d slot is at the small end of the correlation's range, hence the wide band (x 2.2).
  const double b = scene.geometry.outlet_diameter, d = scene.particles.diameter_min;
  const double rho_p = scene.materials[scene.MaterialIndex(scene.particles.material)].density;
  const double hopper_factor =
      std::pow(std::tan(scene.geometry.half_angle) * std::tan(45.0 * M_PI / 180.0), -0.35);
  const double low = PlaneBeverloo(0.95, 2.0, 0.58 * rho_p, b, d);
  const double high = PlaneBeverloo(1.03 * hopper_factor, 1.0, 0.62 * rho_p, b, d);
  const auto j = nlohmann::json::parse(ReadFile(options.out_dir + "/summary.json"));
  const double per_depth = j["mass_flow_per_depth"].get<double>();
  std::printf(
      "[oracle] slot mass flow per depth %.4g kg/(m s), plane-flow Beverloo band [%.4g, %.4g]\n",
      per_depth, low, high);
  EXPECT_GT(per_depth, low);
  EXPECT_LT(per_depth, high);
  EXPECT_NEAR(per_depth, s.mass_flow_steady / scene.geometry.depth, 1e-12 * per_depth);
  EXPECT_EQ(j["geometry"], "slot");
  EXPECT_DOUBLE_EQ(j["depth"].get<double>(), scene.geometry.depth);

  // Mass is conserved to the particle: inserted = left in the domain + removed by the sink
  // (periodic along y: nothing leaves sideways), and whatever left crossed the outlet plane.
  EXPECT_NEAR(j["initial_mass"].get<double>(),
              j["removed_mass"].get<double>() + j["remaining_mass"].get<double>(),
              1e-12 * j["initial_mass"].get<double>());
  EXPECT_GE(j["discharged_mass"].get<double>(), j["removed_mass"].get<double>() - 1e-15);
  const double particle_mass = rho_p * M_PI / 6.0 * d * d * d;
  EXPECT_NEAR(j["initial_mass"].get<double>() / particle_mass, double(scene.fill.count), 1e-9);

  // The time series has the cone's columns; particles only ever leave.
  const CsvTable ts = CsvTable::Read(options.out_dir + "/timeseries.csv");
  for (const char* c : {"t", "v_outlet", "mass_flow", "discharged_mass", "particles_left",
                        "outlet_solid_fraction", "v_mean_axial", "particles_in_zone"})
    EXPECT_NO_THROW(ts.Column(c)) << c;
  const auto left = ts.ColumnValues("particles_left");
  for (std::size_t i = 1; i < left.size(); ++i) EXPECT_LE(left[i], left[i - 1]);
  // Across the slot: faster in the middle than at the edges (the plane-flow Fig. 7).
  const CsvTable profile = CsvTable::Read(options.out_dir + "/slot_profile.csv");
  const auto v = profile.ColumnValues("v_axial");
  const auto xi = profile.ColumnValues("x_over_half_width");
  ASSERT_EQ(v.size(), 2u * static_cast<std::size_t>(scene.output.radial_bins));
  EXPECT_NEAR(xi.front(), -1.0 + 0.5 / scene.output.radial_bins, 1e-12);  // strips of 1/radial_bins
  EXPECT_GT(v[v.size() / 2], v.front());
  EXPECT_GT(v[v.size() / 2 - 1], v.back());
  EXPECT_FALSE(std::filesystem::exists(options.out_dir + "/radial_profile.csv"));
  const CsvTable fields = CsvTable::Read(options.out_dir + "/fields_t0.0300.csv");
  EXPECT_NO_THROW(fields.Column("x"));
  EXPECT_NO_THROW(fields.Column("z"));
  EXPECT_TRUE(std::filesystem::exists(options.out_dir + "/hopper.vtp"));
}

// TOMAS sees the slot as its wedge (m = 0): b is the slot width, the mass flow is per
// slot_length = depth; a cone stays a cone.
TEST(SlotRun, SceneMapsToTheTomasWedge) {
  const HopperScene slot = ReadScene(kScenes + "small_slot.toml");
  const tomas::OutflowParameters p = TomasParametersOf(slot, 0.4);
  EXPECT_EQ(p.shape, tomas::HopperShape::kWedge);
  EXPECT_DOUBLE_EQ(p.outlet_width, 7e-3);
  EXPECT_DOUBLE_EQ(p.slot_length, 6e-3);
  EXPECT_DOUBLE_EQ(p.hopper_half_angle, 20.0 * M_PI / 180.0);
  const tomas::OutflowParameters cone =
      TomasParametersOf(ReadScene(kScenes + "small_free_flowing.toml"), 0.4);
  EXPECT_EQ(cone.shape, tomas::HopperShape::kCone);
}

}  // namespace
}  // namespace silo::hopper
