// The virtual shear tester as a material test (issue 14): cohesion raises sigma_c monotonically
// over three levels, two fill seeds agree within the cell's scatter, and the wall test of
// non-cohesive spheres obeys the Coulomb bound tau_w / sigma_w <= mu. Small cell (6 x 6 x 8
// diameters, ~330 spheres, E = 10 MPa, d = 1 mm, e = 0.5, mu = 0.5) at 1 kPa, one level, I = 1e-3:
// ~10-20 s per run in Release on one core.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "silo/hopper/shear_cell.hpp"
#include "silo/tomas/shear_test.hpp"
#include "silo/tomas/shear_test_evaluation.hpp"
#include "small_cell.hpp"

namespace silo::hopper {
namespace {

using testing::SmallShearCell;

tomas::jenike::MohrCircles CirclesOf(const ShearTestResult& r) {
  tomas::jenike::ShearTest test;
  tomas::jenike::ConsolidationLevel level;
  level.pre_shear = {r.levels[0].pre_shear.sigma, r.levels[0].pre_shear.tau};
  for (const auto& q : r.levels[0].shear) level.shear.push_back({q.sigma, q.tau});
  test.levels.push_back(level);
  return tomas::jenike::EvaluateShearTest(test).levels[0].circles;
}

TEST(ShearCellMaterial, CohesionRaisesSigmaCMonotonicallyOverThreeLevels) {
  // k = 0, 0.2 and 0.3 MJ/m^3 at 1 kPa: the sjkr pull-off force at the equilibrium overlap is
  // 0, ~2 and ~3 times the mean load per contact (sigma d^2 = 1e-3 N); 0.5 MJ/m^3 is beyond what
  // E = 10 MPa holds (the overlap watchdog stops it at 10 % of the radius). Each step must raise
  // sigma_c by more than the cell's scatter of the intercept (the k = 0 fits give |sigma_c| up to
  // ~0.07 sigma_1, docs/shear_test.md), so the required rise is 0.1 sigma_1.
  const double levels[] = {0.0, 0.2e6, 0.3e6};
  double previous = -1, sigma_1 = 0;
  for (double k : levels) {
    const auto c = CirclesOf(RunShearTests(SmallShearCell(k)));
    std::printf(
        "k = %.3g J/m^3: tau_c %.4g Pa, phi_lin %.2f deg, sigma_1 %.4g Pa, sigma_c %.4g Pa\n", k,
        c.tau_c, c.phi_lin * 180 / std::numbers::pi, c.sigma_1, c.sigma_c);
    RecordProperty("sigma_c_k" + std::to_string(int(k)), std::to_string(c.sigma_c));
    if (previous >= 0) {
      EXPECT_GT(c.sigma_c, previous + 0.1 * sigma_1) << "k = " << k;
    }
    previous = c.sigma_c;
    sigma_1 = c.sigma_1;
  }
}

TEST(ShearCellMaterial, TwoSeedsAgreeWithinTheScatter) {
  // Two fills of the non-cohesive cell: the steady pre-shear tau/sigma of one run scatters by about
  // 5 % (the drift of tau/sigma between the last two quarters of a pre-shear is 3-10 % in this
  // cell, docs/shear_test.md), so two seeds must agree within 10 % and their linear-locus angles
  // within 4 deg.
  const auto a = RunShearTests(SmallShearCell(0.0, 1)), b = RunShearTests(SmallShearCell(0.0, 2));
  const double ra = a.levels[0].pre_shear.tau / a.levels[0].pre_shear.sigma;
  const double rb = b.levels[0].pre_shear.tau / b.levels[0].pre_shear.sigma;
  const auto ca = CirclesOf(a), cb = CirclesOf(b);
  std::printf("seed 1: tau/sigma %.4f phi_lin %.2f deg rho_b %.4g; seed 2: %.4f %.2f deg %.4g\n",
              ra, ca.phi_lin * 180 / std::numbers::pi, a.levels[0].pre_shear.bulk_density, rb,
              cb.phi_lin * 180 / std::numbers::pi, b.levels[0].pre_shear.bulk_density);
  EXPECT_NEAR(ra, rb, 0.1 * 0.5 * (ra + rb));
  EXPECT_NEAR(ca.phi_lin, cb.phi_lin, 4.0 * std::numbers::pi / 180);
  EXPECT_NEAR(a.levels[0].pre_shear.bulk_density, b.levels[0].pre_shear.bulk_density,
              0.02 * a.levels[0].pre_shear.bulk_density);  // solid fraction to 2 %
}

TEST(ShearCellMaterial, WallTestObeysTheCoulombBound) {
  // Non-cohesive spheres sliding on a flat wall: each contact's tangential force is at most mu
  // times its normal force, so tau_w / sigma_w <= mu_w = 0.5 (5 % allowed for the stress noise of
  // the lid: sigma is the mean of the forces on the two layers). Rolling lets it be well below mu.
  ShearCellScene s = SmallShearCell(0.0);
  s.procedure.wall_stresses = {1000};
  s.procedure.wall_strain_per_point = 0.2;
  const ShearTestResult r = RunShearTests(s);
  ASSERT_EQ(r.wall.size(), 1u);
  const ShearRun& w = r.wall[0];
  std::printf("wall: sigma_w %.4g Pa tau_w %.4g Pa (%.3f), I %.3g\n", w.sigma, w.tau,
              w.tau / w.sigma, w.inertial_number);
  EXPECT_NEAR(w.sigma, 1000.0, 50.0);
  EXPECT_GT(w.tau, 0.0);
  EXPECT_LT(w.tau / w.sigma, 0.5 * 1.05);
  EXPECT_LE(w.inertial_number, kQuasiStaticInertialNumber * (1 + 1e-9));
}

}  // namespace
}  // namespace silo::hopper
