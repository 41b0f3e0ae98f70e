// Yield locus, Mohr circles and Warren Spring fits against loci built by hand.
#include "silo/tomas/yield_locus.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/tomas/shear_test_evaluation.hpp"

namespace silo::tomas::jenike {
namespace {

// A level built from a known locus tau = tan(phi) sigma + tau_c and a known steady-state circle
// (centre p, radius R = (p + a) sin phi, tangent to the locus): the pre-shear point is on that
// circle, left of its top and right of the tangent point, as in a real test.
struct SyntheticLevel {
  double phi = DegToRad(32), tau_c = 800, p = 6000;
  double a() const { return tau_c / std::tan(phi); }
  double R() const { return (p + a()) * std::sin(phi); }
  ConsolidationLevel Level() const {
    ConsolidationLevel l;
    const double x = 0.2 * R();
    l.pre_shear = {p - x, std::sqrt(R() * R() - x * x)};
    for (double s : {1000.0, 2000.0, 3000.0}) l.shear.push_back({s, std::tan(phi) * s + tau_c});
    return l;
  }
};

TEST(YieldLocus, SyntheticShearTestRecoversSigmaCAndPhiE) {
  // Exact data: least squares and the quadratic are exact up to rounding, so 1e-6 (the issue's
  // tolerance) is met with orders of magnitude to spare.
  const SyntheticLevel syn;
  const auto level = syn.Level();
  const auto locus = FitLinearYieldLocus(level.shear);
  EXPECT_NEAR(locus.phi_lin, syn.phi, 1e-9);
  EXPECT_NEAR(locus.tau_c, syn.tau_c, 1e-6);
  EXPECT_LT(locus.rms_residual, 1e-9);
  const auto c = EvaluateMohrCircles(locus, level.pre_shear);
  const double sigma_c = 2 * syn.tau_c * (1 + std::sin(syn.phi)) / std::cos(syn.phi);
  const double phi_e = std::asin(syn.R() / syn.p);
  EXPECT_NEAR(c.sigma_c / sigma_c, 1.0, 1e-6);
  EXPECT_NEAR(c.phi_e, phi_e, 1e-6);
  EXPECT_NEAR(c.sigma_1 / (syn.p + syn.R()), 1.0, 1e-6);
  EXPECT_NEAR(c.sigma_2 / (syn.p - syn.R()), 1.0, 1e-6);
  // The same through the whole evaluation (two levels so that a flow function is fitted).
  ShearTest test;
  SyntheticLevel syn2;
  syn2.p = 9000;
  syn2.tau_c = 1100;
  test.levels = {level, syn2.Level()};
  const auto ev = EvaluateShearTest(test);
  EXPECT_NEAR(ev.levels[0].circles.phi_e, phi_e, 1e-6);
  EXPECT_NEAR(ev.levels[1].circles.phi_e, std::asin(syn2.R() / syn2.p), 1e-6);
  ASSERT_TRUE(ev.flow_function);
}

TEST(YieldLocus, MohrCircleIdentities) {
  // The unconfined circle (through the origin, diameter sigma_c) is tangent to the locus:
  // distance from its centre to the line equals its radius, for any phi and tau_c (1e-9 relative,
  // rounding only). And phi_e satisfies sin phi_e = (s1 - s2)/(s1 + s2).
  for (double phi_deg : {15.0, 30.0, 45.0, 60.0})
    for (double tau_c : {10.0, 500.0, 2e4}) {
      const double phi = DegToRad(phi_deg);
      const double sc = UnconfinedYieldStrength(tau_c, phi);
      const double distance = (std::tan(phi) * sc / 2 + tau_c) * std::cos(phi);
      EXPECT_NEAR(distance / (sc / 2), 1.0, 1e-9) << phi_deg << " " << tau_c;
    }
  const SyntheticLevel syn;
  const auto c = EvaluateMohrCircles(FitLinearYieldLocus(syn.Level().shear), syn.Level().pre_shear);
  EXPECT_NEAR(std::sin(c.phi_e), (c.sigma_1 - c.sigma_2) / (c.sigma_1 + c.sigma_2), 1e-12);
  // The steady-state circle is tangent to the locus too.
  const double dist = (std::tan(c.phi_lin) * c.centre + c.tau_c) * std::cos(c.phi_lin);
  EXPECT_NEAR(dist / c.radius, 1.0, 1e-9);
  // Its tangent point lies at or below the pre-shear stress (the measured part of the locus).
  EXPECT_LE(c.centre - c.radius * std::sin(c.phi_lin), syn.Level().pre_shear.sigma);
}

TEST(YieldLocus, ResidualsOfANoisyLocus) {
  // Worked by hand: the +10, -10, +10 Pa pattern on tau = 0.6 sigma + 800 has mean 10/3 Pa and no
  // trend, so the least-squares line is tau = 0.6 sigma + 803.33 and the residuals are exactly
  // +20/3, -40/3, +20/3 Pa (they sum to zero: normal equations). The rms under the header's
  // definition sqrt(sum r^2 / n) is sqrt((800/3) / 3) = sqrt(800/9) = 9.428 Pa; the other
  // normalisations give sqrt(800/3 / 2) = 11.55 (n - 1) and sqrt(800/3) = 16.33 (n - 2), so the
  // 1e-9 Pa tolerance (rounding on stresses of ~3e3 Pa) tells them apart.
  std::vector<StressPoint> pts = {{1000, 1400 + 10}, {2000, 2000 - 10}, {3000, 2600 + 10}};
  const auto l = FitLinearYieldLocus(pts);
  ASSERT_EQ(l.residuals.size(), 3u);
  EXPECT_NEAR(l.residuals[0], 20.0 / 3, 1e-9);
  EXPECT_NEAR(l.residuals[1], -40.0 / 3, 1e-9);
  EXPECT_NEAR(l.residuals[2], 20.0 / 3, 1e-9);
  EXPECT_NEAR(l.rms_residual, std::sqrt(800.0 / 9), 1e-9);
  EXPECT_NEAR(std::tan(l.phi_lin), 0.6, 1e-12);
  EXPECT_NEAR(l.tau_c, 800 + 10.0 / 3, 1e-9);
}

TEST(YieldLocus, NearZeroCohesionIsClampedNotNegative) {
  // Noise around zero cohesion can fit tau_c < 0: sigma_c is reported 0 and flagged, never < 0.
  std::vector<StressPoint> pts = {{1000, 590}, {2000, 1200}, {3000, 1790}};
  const auto l = FitLinearYieldLocus(pts);
  ASSERT_LT(l.tau_c, 0);
  const auto c = EvaluateMohrCircles(l, {4000, 2300});
  EXPECT_EQ(c.sigma_c, 0.0);
  EXPECT_TRUE(c.cohesion_clamped);
  EXPECT_TRUE(std::isfinite(c.phi_e));
}

TEST(YieldLocus, PreShearAboveTheLocusIsAnInputError) {
  std::vector<StressPoint> pts = {{1000, 1400}, {2000, 2000}, {3000, 2600}};
  const auto l = FitLinearYieldLocus(pts);
  // The locus gives 3800 Pa at 5000 Pa; 4500 Pa lies above it: no tangent circle through it.
  EXPECT_THROW(EvaluateMohrCircles(l, {5000, 4500}, InputLocation{"t.toml", 7}), InputError);
  try {
    EvaluateMohrCircles(l, {5000, 4500}, InputLocation{"t.toml", 7});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.toml:7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("above the fitted yield locus"), std::string::npos);
  }
}

TEST(YieldLocus, OnePointIsRejected) {
  EXPECT_THROW(FitLinearYieldLocus({{1000, 900}}), InvalidParameters);
}

TEST(WarrenSpring, RecoversAKnownLocus) {
  // (tau/C)^n = (sigma + T)/T with C = 500 Pa, T = 300 Pa, n = 1.4, sampled exactly: the bounded
  // golden-section search on n converges to 1e-10, so 1e-5 relative on all three is safe.
  const double C = 500, T = 300, n = 1.4;
  std::vector<StressPoint> pts;
  for (double s : {200.0, 800.0, 1600.0, 2800.0, 4000.0})
    pts.push_back({s, C * std::pow((s + T) / T, 1 / n)});
  const auto w = FitWarrenSpring(pts);
  ASSERT_TRUE(w);
  EXPECT_NEAR(w->exponent, n, 1e-5 * n);
  EXPECT_NEAR(w->cohesion, C, 1e-5 * C);
  EXPECT_NEAR(w->tensile, T, 1e-5 * T);
  EXPECT_LT(w->rms_residual, 1e-3);
}

}  // namespace
}  // namespace silo::tomas::jenike
