// Flow-function fits and their intersection with the ff line.
#include "silo/tomas/flow_function.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "silo/core/error.hpp"
#include "silo/tomas/critical_outlet.hpp"

namespace silo::tomas::jenike {
namespace {

std::vector<FlowFunctionPoint> Sample(const FlowFunction& f) {
  std::vector<FlowFunctionPoint> pts;
  for (double s : {1000.0, 2000.0, 4000.0, 8000.0}) pts.push_back({s, f(s)});
  return pts;
}

TEST(FlowFunction, LinearAndPowerLawFitsRecoverExactData) {
  // Exact samples: both fits are exact up to rounding (1e-9 relative).
  const auto lin = FitFlowFunction(Sample(FlowFunction::Linear(500, 0.2)));
  EXPECT_NEAR(lin.linear.intercept, 500, 1e-9 * 500);
  EXPECT_NEAR(lin.linear.slope, 0.2, 1e-9);
  EXPECT_EQ(lin.chosen.model, FlowFunctionModel::kLinear);
  // The tutorial's sigma_c = sigma_1^0.68 in kPa.
  const auto pw = FitFlowFunction(Sample(FlowFunction::PowerLaw(1000, 0.68)));
  ASSERT_TRUE(pw.power_law);
  EXPECT_NEAR(pw.power_law->coefficient, 1000, 1e-9 * 1000);
  EXPECT_NEAR(pw.power_law->exponent, 0.68, 1e-9);
  EXPECT_EQ(pw.chosen.model, FlowFunctionModel::kPowerLaw);
  EXPECT_NE(pw.reason.find("power law"), std::string::npos);
  EXPECT_DOUBLE_EQ(pw.sigma_1_min, 1000);
  EXPECT_DOUBLE_EQ(pw.sigma_1_max, 8000);
}

TEST(FlowFunction, ChoiceIsHonouredAndExplained) {
  const auto pts = Sample(FlowFunction::PowerLaw(1000, 0.68));
  EXPECT_EQ(FitFlowFunction(pts, FlowFunctionChoice::kLinear).chosen.model,
            FlowFunctionModel::kLinear);
  // A zero sigma_c rules out the power law: auto falls back to linear and says why.
  auto zero = pts;
  zero[0].sigma_c = 0;
  const auto fits = FitFlowFunction(zero);
  EXPECT_FALSE(fits.power_law);
  EXPECT_NE(fits.reason.find("every sigma_c > 0"), std::string::npos);
  EXPECT_THROW(FitFlowFunction(zero, FlowFunctionChoice::kPowerLaw), InvalidParameters);
  EXPECT_THROW(FitFlowFunction({{1000, 500}}), InvalidParameters);
  EXPECT_THROW(ParseFlowFunctionChoice("cubic"), InvalidParameters);
}

TEST(FlowFunctionIntersection, AnalyticCases) {
  // Linear sigma_c = a + b s meets s/ff at s = a / (1/ff - b) (exact, 1e-12 relative).
  const auto cross = IntersectFlowFunction(FlowFunction::Linear(500, 0.2), 1.5);
  ASSERT_EQ(cross.verdict, Verdict::kOk);
  EXPECT_NEAR(cross.sigma_1, 500 / (1 / 1.5 - 0.2), 1e-12 * cross.sigma_1);
  // Power law with n < 1: s = s_r (c / (s_r / ff))^(1/(1-n)).
  const auto p = IntersectFlowFunction(FlowFunction::PowerLaw(1000, 0.68), 1.4);
  EXPECT_NEAR(p.sigma_1, 1000 * std::pow(1.4, 1 / 0.32), 1e-9 * p.sigma_1);
  // No cohesion, or a flow function below the ff line everywhere: free-flowing.
  EXPECT_EQ(IntersectFlowFunction(FlowFunction::Linear(0, 0.3), 1.5).verdict,
            Verdict::kFreeFlowing);
  EXPECT_EQ(IntersectFlowFunction(FlowFunction::Linear(-20, 0.3), 1.5).verdict,
            Verdict::kFreeFlowing);
  EXPECT_EQ(IntersectFlowFunction(FlowFunction::PowerLaw(0, 0.5), 1.5).verdict,
            Verdict::kFreeFlowing);
  // Above the line everywhere (slope >= 1/ff with cohesion) or for large sigma_1 (n > 1).
  EXPECT_EQ(IntersectFlowFunction(FlowFunction::Linear(100, 0.9), 1.5).verdict,
            Verdict::kAlwaysArching);
  EXPECT_EQ(IntersectFlowFunction(FlowFunction::PowerLaw(100, 1.2), 1.5).verdict,
            Verdict::kAlwaysArching);
  EXPECT_THROW(IntersectFlowFunction(FlowFunction::Linear(1, 0.1), 0.0), InvalidParameters);
}

}  // namespace
}  // namespace silo::tomas::jenike
