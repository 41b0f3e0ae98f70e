// The virtual shear tester as a material test (issue 14): cohesion raises sigma_c monotonically
// over three levels, two fill seeds agree within the cell's scatter, and the wall test of
// non-cohesive spheres obeys the Coulomb bound tau_w / sigma_w <= mu. Small cell (6 x 6 x 8
// diameters, ~330 spheres, E = 10 MPa, d = 1 mm, e = 0.5, mu = 0.5) at 1 kPa, one level, I = 1e-3:
// ~10-20 s per run in Release on one core.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "silo/hopper/shear_cell.hpp"
#include "silo/tomas/shear_test.hpp"
#include "silo/tomas/yield_locus.hpp"
#include "small_cell.hpp"

namespace silo::hopper {
namespace {

using testing::SmallShearCell;

// The (sigma, tau) points of the first level's shears to failure.
std::vector<tomas::jenike::StressPoint> ShearPointsOf(const ShearTestResult& r) {
  std::vector<tomas::jenike::StressPoint> points;
  for (const auto& q : r.levels[0].shear) points.push_back({q.sigma, q.tau});
  return points;
}

TEST(ShearCellMaterial, CohesionRaisesSigmaCMonotonicallyOverThreeLevels) {
  // k = 0, 0.2 and 0.3 MJ/m^3 at 1 kPa: the sjkr pull-off force at the equilibrium overlap is
  // 0, ~2 and ~3 times the mean load per contact (sigma d^2 = 1e-3 N); 0.5 MJ/m^3 is beyond what
  // E = 10 MPa holds (the overlap watchdog stops it at 10 % of the radius). sigma_c is that of
  // the linear locus through the shear points (the circle through the origin tangent to it,
  // UnconfinedYieldStrength, as in the Mohr construction), which needs no pre-shear point: in
  // about a quarter of this small cell's fills at k = 0 the pre-shear point lies above the locus
  // and no steady-state circle exists (docs/shear_test.md), so the Mohr construction of one fill
  // is no basis for a test. Each step must raise sigma_c by more than the cell's scatter of the
  // intercept (the k = 0 fits give sigma_c up to ~0.07 sigma_1), so the required rise is
  // 0.12 sigma_pre: 0.1 sigma_1 at this cell's sigma_1 = 1.2-1.5 sigma_pre, the bound this test
  // had when it took sigma_1 from the Mohr construction (measured 0, 181, 628 Pa then).
  const double levels[] = {0.0, 0.2e6, 0.3e6};
  double previous = 0;
  bool first = true;
  for (double k : levels) {
    const ShearTestResult r = RunShearTests(SmallShearCell(k));
    const tomas::jenike::LinearYieldLocus locus =
        tomas::jenike::FitLinearYieldLocus(ShearPointsOf(r));
    // A slightly negative intercept (noise at k = 0) counts as none, as in EvaluateMohrCircles.
    const double sigma_c =
        tomas::jenike::UnconfinedYieldStrength(std::max(0.0, locus.tau_c), locus.phi_lin);
    const double sigma_pre = r.levels[0].pre_shear.sigma;
    std::printf(
        "k = %.3g J/m^3: tau_c %.4g Pa, phi_lin %.2f deg, sigma_pre %.4g Pa, sigma_c %.4g Pa\n", k,
        locus.tau_c, locus.phi_lin * 180 / std::numbers::pi, sigma_pre, sigma_c);
    RecordProperty("sigma_c_k" + std::to_string(int(k)), std::to_string(sigma_c));
    if (!first) {
      EXPECT_GT(sigma_c, previous + 0.12 * sigma_pre) << "k = " << k;
    }
    previous = sigma_c;
    first = false;
  }
}

TEST(ShearCellMaterial, TwoSeedsAgreeWithinTheScatter) {
  // Two fills of the non-cohesive cell, each against the scatter of the cell measured over 112
  // fills (seeds 1-56, on two builds whose kernels differ by rounding, issue 12's eighth pass in
  // docs/dem.md): pre-shear tau/sigma 0.374 (sd 0.037), angle of the linear locus 22.4 deg
  // (sd 2.1), bulk density 699.5 kg/m^3 (sd 5.4). Each fill must lie within 4 sd of those means,
  // and the two fills must differ (they are independent). Two seeds of one build agree far
  // less closely than the 10 % and 4 deg this test asked before: that bound held for seeds 1
  // and 2 by chance and failed once rounding in the damping moved the trajectories. The angle
  // is the least-squares locus through the shear points alone: in a quarter of the fills (13
  // and 14 of 56) the pre-shear point lies above that locus and no Mohr circle exists
  // (EvaluateShearTest refuses it), which is this small cell's scatter, not a fault.
  double ratio[2], phi_deg[2], density[2];
  for (int fill = 0; fill < 2; ++fill) {
    const ShearTestResult r = RunShearTests(SmallShearCell(0.0, fill + 1));
    ratio[fill] = r.levels[0].pre_shear.tau / r.levels[0].pre_shear.sigma;
    phi_deg[fill] =
        tomas::jenike::FitLinearYieldLocus(ShearPointsOf(r)).phi_lin * 180 / std::numbers::pi;
    density[fill] = r.levels[0].pre_shear.bulk_density;
    std::printf("seed %d: tau/sigma %.4f phi_lin %.2f deg rho_b %.4g kg/m^3\n", fill + 1,
                ratio[fill], phi_deg[fill], density[fill]);
    EXPECT_NEAR(ratio[fill], 0.374, 4 * 0.037) << "seed " << fill + 1;
    EXPECT_NEAR(phi_deg[fill], 22.4, 4 * 2.1) << "seed " << fill + 1;
    EXPECT_NEAR(density[fill], 699.5, 4 * 5.4) << "seed " << fill + 1;
  }
  EXPECT_NE(ratio[0], ratio[1]);  // two different fills, not one twice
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
