// The virtual shear tester as a material test (issue 14): cohesion raises sigma_c monotonically
// over three levels (small cell: 6 x 6 x 8 diameters, ~330 spheres, E = 10 MPa, d = 1 mm, e = 0.5,
// mu = 0.5, at 1 kPa, one level, I = 1e-3: ~10-20 s per run in Release on one core), and a seed
// ensemble of a tiny cell matches its measured reference in the pre-shear friction, the bulk
// density and the wall friction, whose points obey the Coulomb bound tau_w / sigma_w <= mu.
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

// A seed ensemble of the tiny cell (TinyShearCell: 4 x 4 x 5 d, ~90 spheres, I = 1e-3, 1 kPa,
// non-cohesive, mu = mu_w = 0.5), eight fills of seeds 101-108, against this cell's reference
// measured over 64 other fills (seeds 1-64, this build, a scratch loop over TinyShearCell, not
// kept; the wall over seeds 1-48, see below):
//   pre-shear tau/sigma 0.368 (sd 0.082), bulk density 690.2 kg/m^3 (sd 11.7),
//   wall tau_w/sigma_w 0.248 (sd 0.049).
// The mean of eight fills must lie within 3.5 standard errors (sd / sqrt 8) of the reference mean
// (a correct cell fails 1 in 2000 per quantity); the fills must differ as independent fills do:
// the sample sd of the eight within 0.3-1.9 reference sd (chi-square with 7 degrees of freedom:
// each side below 1e-3 for a correct cell), which a seed that changed nothing (sd 0) or fills
// that shared a start fail. Each wall point must carry its load (sigma_w within 5 % of 1 kPa, the
// lid's stress noise) at the requested I and obey the Coulomb bound tau_w / sigma_w <= mu_w (5 %
// for the noise): a lower bound beside the one-sided physics is the ensemble mean's. But this
// tiny cell's wall test does not always carry its load: of the 48 reference fills 2 (seeds 16 and
// 44) lost it entirely (sigma_w ~ 1e-14 Pa, tau_w / sigma_w 1.47 and -0.28, reported as a wall
// point all the same), and here seed 103 holds 841 Pa. Such fills are counted and left out of the
// wall statistics (the reference too), not hidden: a tester that lost more fails the count.
TEST(ShearCellMaterial, SeedEnsembleOfATinyCell) {
  constexpr int kFills = 8;
  std::vector<double> ratio, density, wall;
  int unloaded = 0;
  for (int fill = 0; fill < kFills; ++fill) {
    const std::uint64_t seed = 101 + std::uint64_t(fill);
    const ShearTestResult r = RunShearTests(testing::TinyShearCell(seed));
    ratio.push_back(r.levels[0].pre_shear.tau / r.levels[0].pre_shear.sigma);
    density.push_back(r.levels[0].pre_shear.bulk_density);
    ASSERT_EQ(r.wall.size(), 1u);
    const ShearRun& w = r.wall[0];
    std::printf("seed %d: tau/sigma %.4f rho_b %.4g kg/m^3 wall %.4f (sigma_w %.4g Pa)\n",
                int(seed), ratio.back(), density.back(), w.tau / w.sigma, w.sigma);
    EXPECT_LE(w.inertial_number, 1e-3 * (1 + 1e-9)) << "seed " << seed;
    if (std::abs(w.sigma - 1000.0) > 50.0) {  // the wall point lost its load
      ++unloaded;
      for (const std::string& warning : r.warnings) std::printf("  warning: %s\n", warning.c_str());
      continue;
    }
    wall.push_back(w.tau / w.sigma);
    EXPECT_GT(w.tau, 0.0) << "seed " << seed;
    EXPECT_LT(w.tau / w.sigma, 0.5 * 1.05) << "seed " << seed;
  }
  // Fills whose wall point lost its load: 2 (lost entirely) and 1 (841 Pa, seed 103) of 56
  // measured; 2 of 8 allowed (3 or more: about 1 % at that rate).
  EXPECT_LE(unloaded, 2);
  ASSERT_GE(wall.size(), 6u);
  const auto check = [&](const char* what, const std::vector<double>& v, double mean, double sd) {
    double m = 0;
    for (double x : v) m += x / double(v.size());
    double ss = 0;
    for (double x : v) ss += (x - m) * (x - m);
    const double s = std::sqrt(ss / double(v.size() - 1));
    std::printf("%s: mean %.4f (reference %.4f), sd %.4f (reference %.4f)\n", what, m, mean, s, sd);
    RecordProperty(std::string(what) + "_mean", std::to_string(m));
    EXPECT_NEAR(m, mean, 3.5 * sd / std::sqrt(double(v.size()))) << what;
    EXPECT_GT(s, 0.3 * sd) << what;
    EXPECT_LT(s, 1.9 * sd) << what;
  };
  check("pre-shear tau/sigma", ratio, 0.368, 0.082);
  check("bulk density", density, 690.2, 11.7);
  check("wall tau_w/sigma_w", wall, 0.248, 0.049);
}

}  // namespace
}  // namespace silo::hopper
