// The virtual shear tester on a small cell (6 x 6 x 8 diameters, about 330 spheres, E = 10 MPa,
// d = 1 mm, e = 0.5, mu = 0.5, at 1 kPa): each DEM run takes ~10 s in Release on one core; the
// runs are shared between tests (computed once).
#include "silo/hopper/shear_cell.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "silo/core/error.hpp"
#include "silo/hopper/shear_cell_io.hpp"
#include "silo/tomas/shear_test.hpp"
#include "silo/tomas/shear_test_evaluation.hpp"
#include "small_cell.hpp"

namespace silo::hopper {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

using testing::SmallShearCell;

const ShearTestResult& NonCohesive() {
  static const ShearTestResult r = RunShearTests(SmallShearCell(0.0));
  return r;
}
const ShearTestResult& Cohesive() {
  // k = 0.2 MJ/m^3: the sjkr pull-off force at the equilibrium overlap (k pi R delta_eq, ~2e-3 N)
  // is about twice the load per contact at 1 kPa (sigma d^2 = 1e-3 N).
  static const ShearTestResult r = RunShearTests(SmallShearCell(0.2e6));
  return r;
}

double Mean(const std::vector<ShearSample>& c, double (*f)(const ShearSample&), std::size_t from) {
  double s = 0;
  for (std::size_t i = from; i < c.size(); ++i) s += f(c[i]);
  return s / double(c.size() - from);
}

TEST(ShearCell, InertialNumber) {
  // I = gamma_dot d sqrt(rho/sigma): 1 /s x 1 mm x sqrt(1000/1000) = 1e-3.
  EXPECT_DOUBLE_EQ(InertialNumber(1.0, 1e-3, 1000.0, 1000.0), 1e-3);
  EXPECT_NEAR(ShearSpeedForInertialNumber(1e-3, 0.01, 1e-3, 1000.0, 1000.0), 0.01, 1e-15);
  // Faster than quasi-static is refused unless asked for, with the reason.
  ShearCellScene s = SmallShearCell(0.0);
  s.procedure.inertial_number = 2e-3;
  std::string error;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("allow_fast_shear"), std::string::npos) << error;
  EXPECT_THROW(RunShearTests(s), InvalidParameters);
  s.procedure.allow_fast_shear = true;
  EXPECT_TRUE(s.IsValid(&error)) << error;
  // Every shear phase of a run is at the requested I (computed from its own stress and gap).
  const auto& r = NonCohesive();
  EXPECT_NEAR(r.max_inertial_number, 1e-3, 1e-12);
  for (const auto& q : r.levels[0].shear) EXPECT_NEAR(q.inertial_number, 1e-3, 1e-12);
}

TEST(ShearCell, ServoHoldsTheNormalStress) {
  // Block averages (1/400 strain) of sigma over the steady part of the pre-shear and over each
  // shear to failure: within 3 % of the target on average (the lid is a damped mass: the mean
  // contact force equals the load), single blocks within 15 % (contact-force noise of ~50 contacts
  // under a 6 d x 6 d lid).
  const auto& r = NonCohesive();
  const auto sigma = [](const ShearSample& s) { return s.sigma; };
  const auto& pre = r.levels[0].pre_shear;
  const std::size_t from = pre.curve.size() / 4;
  EXPECT_NEAR(Mean(pre.curve, sigma, from), 1000.0, 30.0);
  for (std::size_t i = from; i < pre.curve.size(); ++i)
    EXPECT_NEAR(pre.curve[i].sigma, 1000.0, 150.0) << i;
  for (const auto& q : r.levels[0].shear) {
    EXPECT_NEAR(Mean(q.curve, sigma, 0), q.sigma_target, 0.03 * q.sigma_target) << q.label;
    EXPECT_NEAR(q.sigma, q.sigma_target, 0.05 * q.sigma_target) << q.label;
  }
}

TEST(ShearCell, FrictionAngleOfNonCohesiveSpheres) {
  // Reference: this cell's own ensemble, 112 fills (seeds 1-56 on two builds, docs/dem.md, issue
  // 12's eighth pass): steady pre-shear tau/sigma 0.374, sd 0.037 between fills. One fill is one
  // draw from that spread, so it is held within 3.5 sd (0.244-0.504, 13.7-26.7 deg: a correct
  // cell fails 1 in 2000). The published quasi-static value for mu = 0.5 spheres (about 0.38,
  // Chialvo, Sun & Sundaresan, PRE 85, 021305 (2012), quoted from memory in docs/shear_test.md and
  // not checked against the paper) is not a test bound here. The mean over fills is tested
  // tighter in ShearCellMaterial.SeedEnsembleOfATinyCell.
  const auto& r = NonCohesive();
  const auto& pre = r.levels[0].pre_shear;
  const double ratio = pre.tau / pre.sigma;
  const double angle = std::atan(ratio) * kDeg;
  RecordProperty("steady_friction_angle_deg", std::to_string(angle));
  std::printf("steady tau/sigma %.4f (%.2f deg), bulk density %.4g kg/m^3\n", ratio, angle,
              pre.bulk_density);
  EXPECT_NEAR(ratio, 0.374, 3.5 * 0.037);
  // Bulk density: the same ensemble's 699.5 kg/m^3, sd 5.4, within 3.5 sd (solid fraction
  // 0.572-0.604, inside the 0.55-0.62 of a sheared random packing of spheres).
  EXPECT_NEAR(pre.bulk_density, 699.5, 3.5 * 5.4);
  // The Jenike chain on the measured points: near zero unconfined yield strength, free flowing.
  tomas::jenike::ShearTest test;
  tomas::jenike::ConsolidationLevel level;
  level.pre_shear = {pre.sigma, pre.tau};
  for (const auto& q : r.levels[0].shear) level.shear.push_back({q.sigma, q.tau});
  test.levels.push_back(level);
  const auto ev = tomas::jenike::EvaluateShearTest(test);
  const auto& c = ev.levels[0].circles;
  EXPECT_LT(c.sigma_c, 0.1 * c.sigma_1) << "sigma_c " << c.sigma_c << " sigma_1 " << c.sigma_1;
  EXPECT_GT(c.phi_lin * kDeg, 15.0);
  EXPECT_LT(c.phi_lin * kDeg, 30.0);
}

TEST(ShearCell, CohesionRaisesTheUnconfinedYieldStrength) {
  const auto sigma_c = [](const ShearTestResult& r) {
    tomas::jenike::ShearTest test;
    tomas::jenike::ConsolidationLevel level;
    level.pre_shear = {r.levels[0].pre_shear.sigma, r.levels[0].pre_shear.tau};
    for (const auto& q : r.levels[0].shear) level.shear.push_back({q.sigma, q.tau});
    test.levels.push_back(level);
    return tomas::jenike::EvaluateShearTest(test).levels[0].circles;
  };
  const auto free = sigma_c(NonCohesive()), sticky = sigma_c(Cohesive());
  RecordProperty("sigma_c_k0", std::to_string(free.sigma_c));
  RecordProperty("sigma_c_k2e5", std::to_string(sticky.sigma_c));
  EXPECT_GT(sticky.tau_c, 0.0);
  EXPECT_GT(sticky.sigma_c, free.sigma_c + 0.1 * sticky.sigma_1)
      << "k = 0: " << free.sigma_c << " Pa, k = 0.2 MJ/m^3: " << sticky.sigma_c << " Pa";
  // Not asserted: that the steady pre-shear tau rises too. With the Coulomb limit on the repulsive
  // force only (docs/dem.md, as LIGGGHTS), sjkr cohesion holds contacts without adding friction,
  // and the measured steady tau at 1 kPa was 363 Pa with k = 0.2 MJ/m^3 against 387 Pa without.
  std::printf(
      "sigma_c: k = 0: %.4g Pa (tau_c %.4g), k = 0.2 MJ/m^3: %.4g Pa (tau_c %.4g), sigma_1 %.4g "
      "Pa\n",
      free.sigma_c, free.tau_c, sticky.sigma_c, sticky.tau_c, sticky.sigma_1);
}

TEST(ShearCell, WrittenFileIsReadByTheJenikeReader) {
  const auto& r = Cohesive();
  const std::string path =
      (std::filesystem::temp_directory_path() / "silo_shear_cell_test.toml").string();
  WriteShearTestFile(r, path);
  const auto test = tomas::jenike::ReadShearTestFile(path);
  ASSERT_EQ(test.levels.size(), 1u);
  const auto& l = test.levels[0];
  EXPECT_NEAR(l.pre_shear.sigma, r.levels[0].pre_shear.sigma, 1e-6 * r.levels[0].pre_shear.sigma);
  EXPECT_NEAR(l.pre_shear.tau, r.levels[0].pre_shear.tau, 1e-6 * r.levels[0].pre_shear.tau);
  ASSERT_EQ(l.shear.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_NEAR(l.shear[i].tau, r.levels[0].shear[i].tau, 1e-6 * l.shear[i].tau);
  ASSERT_TRUE(l.bulk_density.has_value());
  EXPECT_NEAR(*l.bulk_density, r.levels[0].pre_shear.bulk_density, 1e-3);
  EXPECT_NO_THROW(tomas::jenike::EvaluateShearTest(test));
  const std::string dir =
      (std::filesystem::temp_directory_path() / "silo_shear_cell_curves").string();
  const auto files = WriteShearCurves(r, dir);
  EXPECT_EQ(files.size(), 4u);  // pre-shear + 3 shears
  std::filesystem::remove(path);
  std::filesystem::remove_all(dir);
}

TEST(ShearCell, SceneFile) {
  // A file of the tests' own: the shipped shear_paper_demo.toml is tuned by the studies.
  const auto s =
      ReadShearCellScene(std::string(SILO_TEST_DATA_DIR) + "/hopper/shear_scene_file.toml");
  EXPECT_EQ(s.procedure.pre_shear_stresses, (std::vector<double>{50, 150, 450}));
  EXPECT_EQ(s.procedure.inertial_number, 1e-3);
  EXPECT_EQ(s.particle_material.youngs_modulus, 5e6);  // from tiny_cohesive.toml
  EXPECT_EQ(s.procedure.wall_stresses.size(), 3u);
  EXPECT_EQ(s.particle_particle.friction, 0.5);
}

TEST(ShearCell, SceneFileErrors) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string hopper = std::string(SILO_SOURCE_DIR) + "/studies/scenes/small_cohesive.toml";
  const auto read = [&](const std::string& text) {
    const std::string path = (dir / "silo_shear_scene_test.toml").string();
    FILE* f = std::fopen(path.c_str(), "w");
    std::fputs(text.c_str(), f);
    std::fclose(f);
    return ReadShearCellScene(path);
  };
  const std::string ok = "hopper_scene = \"" + hopper +
                         "\"\n[test]\nkind = \"shear_cell\"\n[procedure]\n"
                         "pre_shear_stresses = [100, 300]\n";
  EXPECT_NO_THROW(read(ok));
  EXPECT_THROW(read("hopper_scene = \"" + hopper +
                    "\"\n[test]\nkind = \"hopper\"\n[procedure]\n"
                    "pre_shear_stresses = [100]\n"),
               InputError);
  EXPECT_THROW(read(ok + "pre_shear_strian = 0.3\n"), InputError);         // misspelt key
  EXPECT_THROW(read(ok + "inertial_number = 0.01\n"), InputError);         // not quasi-static
  EXPECT_THROW(read(ok + "shear_fractions = [0.5, 0.25]\n"), InputError);  // not increasing
  EXPECT_NO_THROW(read(ok + "inertial_number = 0.01\nallow_fast_shear = true\n"));
}

}  // namespace
}  // namespace silo::hopper
