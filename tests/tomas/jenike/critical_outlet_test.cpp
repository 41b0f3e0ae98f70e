// Critical point and b_min: Rhodes' worked example, the tutorial cone, verdicts, and the
// stress-dependent iteration.
#include "silo/tomas/critical_outlet.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/tomas/shear_test_evaluation.hpp"

namespace silo::tomas::jenike {
namespace {

constexpr auto kCone = HopperShape::kCone;
double Rad(double deg) { return DegToRad(deg); }

MaterialModel FromPoints(const std::vector<FlowFunctionPoint>& pts, double rho,
                         FlowFunctionChoice choice = FlowFunctionChoice::kAuto) {
  const auto fits = FitFlowFunction(pts, choice);
  MaterialModel m;
  m.flow_function = fits.chosen;
  m.sigma_1_min = fits.sigma_1_min;
  m.sigma_1_max = fits.sigma_1_max;
  m.bulk_density = StressCurve::Constant(rho);
  return m;
}

// Rhodes' worked example (models.md): flow function in kPa, rho_b = 1300, phi_w = 19,
// theta = 27.5, ff = 1.8 -> sigma_crit = 0.83 kPa, H = 2.46, b_min = 0.16 m.
const std::vector<FlowFunctionPoint> kRhodes = {{1300, 780}, {1600, 850}, {2000, 910}, {2400, 970}};

TEST(CriticalOutlet, DefaultOptionsAreValid) {
  std::string msg;
  EXPECT_TRUE(CriticalOutletOptions{}.IsValid(&msg)) << msg;
}

TEST(CriticalOutlet, RhodesWorkedExample) {
  // +-3 % (issue 3): Rhodes reads sigma_crit graphically (0.83 kPa) from four points; any of our
  // fits of those points lands within 3 % of his b_min.
  for (auto choice :
       {FlowFunctionChoice::kAuto, FlowFunctionChoice::kLinear, FlowFunctionChoice::kPowerLaw}) {
    auto m = FromPoints(kRhodes, 1300, choice);
    m.phi_e = StressCurve::Constant(Rad(30));
    m.phi_x = StressCurve::Constant(Rad(19));
    CriticalOutletOptions o;
    o.flow_factor = 1.8;
    const auto r = ComputeCriticalOutlet(kCone, Rad(27.5), m, o);
    ASSERT_EQ(r.verdict, Verdict::kOk) << r.explanation;
    EXPECT_NEAR(*r.b_min, 0.16, 0.03 * 0.16);
    EXPECT_NEAR(*r.sigma_c_crit, 830, 0.03 * 830);
    EXPECT_NEAR(*r.arch_factor, 2.0 + 27.5 / 60, 1e-12);  // Rhodes' H = 2.46
    EXPECT_FALSE(r.extrapolated);
    ASSERT_TRUE(r.mass_flow_limit);  // 27.5 deg is inside the (30, 19) limit of 30.2 deg
    EXPECT_NEAR(RadToDeg(*r.mass_flow_limit), 30.19, 0.01);
  }
}

TEST(CriticalOutlet, RhodesWithTheRadialFieldFlowFactor) {
  // Same case, ff from the ODE (1.85 instead of the chart's 1.8): the larger ff lowers b_min by a
  // few per cent; 5 % of Rhodes' answer covers the chart-reading difference.
  auto m = FromPoints(kRhodes, 1300);
  m.phi_e = StressCurve::Constant(Rad(30));
  m.phi_x = StressCurve::Constant(Rad(19));
  const auto r = ComputeCriticalOutlet(kCone, Rad(27.5), m);
  ASSERT_EQ(r.verdict, Verdict::kOk);
  EXPECT_NEAR(*r.flow_factor, 1.85, 0.01 * 1.85);
  EXPECT_NEAR(*r.b_min, 0.16, 0.05 * 0.16);
  ASSERT_TRUE(r.enstad_flow_factor);
  EXPECT_EQ(r.iterations, 2);  // constant properties: one intersection plus the check
}

TEST(CriticalOutlet, TutorialCone) {
  // Tutorial: cone, theta = 35, ff = 1.4, sigma_c = sigma_1^0.68 (kPa), rho_b = 1800 -> 0.299 m
  // (+-3 %, issue 3). phi_e, phi_x are not given: the mass-flow limit is not checked.
  std::vector<FlowFunctionPoint> pts;
  for (double s : {1.0, 2.0, 4.0, 8.0}) pts.push_back({s * 1000, 1000 * std::pow(s, 0.68)});
  const auto m = FromPoints(pts, 1800);
  CriticalOutletOptions o;
  o.flow_factor = 1.4;
  const auto r = ComputeCriticalOutlet(kCone, Rad(35), m, o);
  ASSERT_EQ(r.verdict, Verdict::kOk);
  EXPECT_NEAR(*r.b_min, 0.299, 0.03 * 0.299);
  EXPECT_FALSE(r.mass_flow_limit);
  // The exact answer of the stated inputs: H sigma_1 / (ff rho g), sigma_1 = 1.4^(1/0.32) kPa.
  const double exact = (2 + 35.0 / 60) * 1000 * std::pow(1.4, 1 / 0.32) / 1.4 / (1800 * 9.81);
  EXPECT_NEAR(*r.b_min, exact, 1e-9 * exact);
  // Without phi_e and phi_x there is nothing to compute ff from.
  EXPECT_THROW(ComputeCriticalOutlet(kCone, Rad(35), m), InvalidParameters);
}

TEST(CriticalOutlet, ArchFactorChoicesAreReported) {
  auto m = FromPoints(kRhodes, 1300);
  m.phi_e = StressCurve::Constant(Rad(30));
  m.phi_x = StressCurve::Constant(Rad(19));
  CriticalOutletOptions o;
  o.flow_factor = 1.8;
  const double jenike = *ComputeCriticalOutlet(kCone, Rad(27.5), m, o).b_min;
  o.arch_factor = ArchFactorChoice::kLeung;
  const auto leung = ComputeCriticalOutlet(kCone, Rad(27.5), m, o);
  EXPECT_NEAR(*leung.arch_factor, (130 + 27.5) / 65, 1e-12);
  EXPECT_NEAR(*leung.b_min / jenike, *leung.arch_factor / (2 + 27.5 / 60), 1e-12);
  o.arch_factor = ArchFactorChoice::kTomas;
  const auto tomas = ComputeCriticalOutlet(kCone, Rad(27.5), m, o);
  EXPECT_NEAR(*tomas.arch_factor, 2 * std::sin(2 * Rad(27.5 + 19)), 1e-12);
  EXPECT_EQ(tomas.arch_factor_choice, ArchFactorChoice::kTomas);
  EXPECT_EQ(ArchFactorFormula(ArchFactorChoice::kLeung, kCone),
            "H = (130 + theta)/65 (Leung et al. 2019)");
}

TEST(CriticalOutlet, NearZeroCohesion) {
  // Hard case: b_min -> 0 continuously as the cohesion vanishes, never NaN; exactly zero
  // cohesion is free-flowing with b_min = 0. b_min is linear in the intercept here (linear flow
  // function, constant ff), so 1 Pa of intercept gives about 1 Pa / (rho g) ~ 1e-4 m.
  MaterialModel m;
  m.bulk_density = StressCurve::Constant(1500);
  m.phi_e = StressCurve::Constant(Rad(40));
  m.phi_x = StressCurve::Constant(Rad(20));
  CriticalOutletOptions o;
  o.compute_mass_flow_limit = false;
  double previous = 1e9;
  for (double a : {100.0, 1.0, 1e-3, 1e-9}) {
    m.flow_function = FlowFunction::Linear(a, 0.1);
    const auto r = ComputeCriticalOutlet(kCone, Rad(20), m, o);
    ASSERT_EQ(r.verdict, Verdict::kOk);
    ASSERT_TRUE(std::isfinite(*r.b_min));
    EXPECT_LT(*r.b_min, previous);
    previous = *r.b_min;
  }
  EXPECT_LT(previous, 1e-9);
  m.flow_function = FlowFunction::Linear(0.0, 0.1);
  const auto r = ComputeCriticalOutlet(kCone, Rad(20), m, o);
  EXPECT_EQ(r.verdict, Verdict::kFreeFlowing);
  EXPECT_EQ(*r.b_min, 0.0);
  EXPECT_STREQ(VerdictName(r.verdict), "free-flowing");
}

TEST(CriticalOutlet, FlowFunctionNeverMeetingTheFfLine) {
  // Hard case, both ways: above sigma_1/ff everywhere (always arching: no b_min) and below it
  // everywhere (free-flowing: b_min = 0).
  MaterialModel m;
  m.bulk_density = StressCurve::Constant(1500);
  m.phi_e = StressCurve::Constant(Rad(40));
  m.phi_x = StressCurve::Constant(Rad(20));
  m.flow_function = FlowFunction::Linear(200, 0.9);  // ff ~ 1.4 -> 1/ff ~ 0.7 < 0.9
  const auto arching = ComputeCriticalOutlet(kCone, Rad(20), m);
  EXPECT_EQ(arching.verdict, Verdict::kAlwaysArching);
  EXPECT_FALSE(arching.b_min);
  EXPECT_STREQ(VerdictName(arching.verdict), "always arching");
  m.flow_function = FlowFunction::PowerLaw(0.0, 0.5);
  EXPECT_EQ(ComputeCriticalOutlet(kCone, Rad(20), m).verdict, Verdict::kFreeFlowing);
}

TEST(CriticalOutlet, FunnelFlowGivesTheLimit) {
  auto m = FromPoints(kRhodes, 1300);
  m.phi_e = StressCurve::Constant(Rad(30));
  m.phi_x = StressCurve::Constant(Rad(19));
  const auto r = ComputeCriticalOutlet(kCone, Rad(32), m);
  EXPECT_EQ(r.verdict, Verdict::kFunnelFlow);
  EXPECT_FALSE(r.b_min);
  ASSERT_TRUE(r.mass_flow_limit);
  EXPECT_NEAR(RadToDeg(*r.mass_flow_limit), 30.19, 0.01);
  EXPECT_NE(r.explanation.find("30.19"), std::string::npos) << r.explanation;
  // A wall rougher than the bulk: funnel flow at any angle.
  m.phi_x = StressCurve::Constant(Rad(33));
  const auto rough = ComputeCriticalOutlet(kCone, Rad(10), m);
  EXPECT_EQ(rough.verdict, Verdict::kFunnelFlow);
  EXPECT_EQ(*rough.mass_flow_limit, 0.0);
}

TEST(CriticalOutlet, StressDependentPropertiesAreIterated) {
  // phi_e, phi_x and rho_b vary with stress: the fixed point must be self-consistent. At the
  // reported sigma_1,crit the properties, ff and the flow function all agree to 1e-8 (the
  // iteration stops at 1e-10 relative change in sigma_1).
  MaterialModel m;
  m.flow_function = FlowFunction::PowerLaw(700, 0.5);
  m.sigma_1_min = 1000;
  m.sigma_1_max = 10000;
  m.phi_e = StressCurve::FromPoints({1000, 10000}, {Rad(48), Rad(38)});
  m.phi_x = StressCurve::FromPoints({500, 8000}, {Rad(24), Rad(17)});
  m.bulk_density = StressCurve::FromPoints({1000, 10000}, {1100, 1300});
  const auto r = ComputeCriticalOutlet(kCone, Rad(15), m);
  ASSERT_EQ(r.verdict, Verdict::kOk) << r.explanation;
  EXPECT_GT(r.iterations, 2);
  const double s1 = *r.sigma_1_crit;
  EXPECT_NEAR(*r.phi_e, m.phi_e(s1), 1e-12);
  EXPECT_NEAR(*r.phi_x, m.phi_x(*r.wall_normal_stress), 1e-9);
  EXPECT_NEAR(r.bulk_density, m.bulk_density(s1), 1e-9);
  const auto ff = ComputeFlowFactor(kCone, *r.phi_e, *r.phi_x, Rad(15));
  ASSERT_TRUE(ff);
  EXPECT_NEAR(*r.flow_factor, ff->flow_factor, 1e-8 * ff->flow_factor);
  EXPECT_NEAR(m.flow_function(s1), s1 / *r.flow_factor, 1e-8 * s1);
  EXPECT_NEAR(*r.b_min, (2 + 15.0 / 60) * *r.sigma_c_crit / (r.bulk_density * 9.81), 1e-12);
}

TEST(CriticalOutlet, ExampleShearTestEndToEnd) {
  // The example file shipped for users gives a finite, ok result at 20 deg (a smoke test of the
  // whole chain; the numbers are checked by the oracle tests above).
  const auto test = ReadShearTestFile(std::string(SILO_TEST_DATA_DIR) + "/jenike/limestone.toml");
  const auto ev = EvaluateShearTest(test);
  MaterialModel m;
  m.flow_function = ev.flow_function->chosen;
  m.sigma_1_min = ev.flow_function->sigma_1_min;
  m.sigma_1_max = ev.flow_function->sigma_1_max;
  m.phi_e = ev.phi_e;
  m.phi_x = ev.wall->phi_x;
  m.bulk_density = *ev.bulk_density;
  const auto r = ComputeCriticalOutlet(kCone, Rad(20), m);
  ASSERT_EQ(r.verdict, Verdict::kOk) << r.explanation;
  EXPECT_GT(*r.b_min, 0.01);
  EXPECT_LT(*r.b_min, 1.0);
}

TEST(CriticalOutlet, InvalidInputsAreNamed) {
  MaterialModel m;
  m.flow_function = FlowFunction::Linear(100, 0.1);
  m.phi_e = StressCurve::Constant(Rad(40));
  m.phi_x = StressCurve::Constant(Rad(20));
  EXPECT_THROW(ComputeCriticalOutlet(kCone, Rad(20), m), InvalidParameters);  // no rho_b
  m.bulk_density = StressCurve::Constant(1500);
  EXPECT_THROW(ComputeCriticalOutlet(kCone, Rad(95), m), InvalidParameters);
  CriticalOutletOptions o;
  o.flow_factor = -1;
  try {
    ComputeCriticalOutlet(kCone, Rad(20), m, o);
    ADD_FAILURE();
  } catch (const InvalidParameters& e) {
    EXPECT_NE(std::string(e.what()).find("flow_factor = -1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace silo::tomas::jenike
