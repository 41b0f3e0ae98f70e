// Closed-form TOMAS outflow (paper Eq. 1) against the oracles of models.md section 1.
#include <gtest/gtest.h>

#include <cmath>

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/tomas/closed_form_outflow.hpp"
#include "silo/tomas/outflow_prediction.hpp"

namespace silo::tomas {
namespace {

TEST(ClosedForm, DerivedOracleRiccati) {
  // models.md: A = 9, K = 3, 1/t76 = 20 1/s, t = 0.2 s -> v = 0.39107611 m/s (closed form and
  // RK4). The oracle has 8 significant digits: tolerance 5e-9 m/s.
  EXPECT_NEAR(TomasVelocity(0.2, 9.0, 3.0, 20.0), 0.39107611, 5e-9);
  const double Q = (20.0 * 20.0 - 3.0 * 3.0) / 9.0;  // so that sqrt(K^2 + Q A) = 20
  const ClosedFormOutflow cf(9.0, 3.0, Q);
  EXPECT_NEAR(cf.t76(), 0.05, 1e-15);
  EXPECT_NEAR(cf.Velocity(0.2), 0.39107611, 5e-9);
  EXPECT_NEAR(cf.StationaryVelocity(), 9.0 / 23.0, 1e-15);
}

TEST(ClosedForm, PaperCaseOracles) {
  // models.md "paper case": values are given to 3 significant digits, so the tolerance is half a
  // unit of the last digit.
  OutflowParameters p;  // defaults are the paper's hopper: b = 20 mm, 10 deg, d = 0.5 mm, eps 0.40
  OutflowPrediction pred = Predict(p);
  EXPECT_NEAR(pred.equation.K, 3.23, 0.005);
  EXPECT_NEAR(*pred.t76, 0.0530, 0.00005);
  EXPECT_NEAR(pred.v_st, 0.444, 0.0005);
  EXPECT_NEAR(pred.v_st_drag_free, 0.527, 0.0005);
  p.porosity = 0.36;
  EXPECT_NEAR(Predict(p).v_st, 0.426, 0.0005);
  p.porosity = 0.40;
  p.b_min = 0.5 * p.outlet_width;
  pred = Predict(p);
  EXPECT_NEAR(*pred.t76, 0.0738, 0.00005);
  EXPECT_NEAR(pred.v_st, 0.292, 0.0005);
  EXPECT_DOUBLE_EQ(pred.b_min_over_b, 0.5);
}

TEST(ClosedForm, DragFreeLimitIsJohansonTanh) {
  // K = 0: v = v_st tanh(t/t76), v_st = sqrt(A/C), t96 = 2 t76, t99 = 3 t76 (exact identities,
  // so only rounding: 1e-12 relative).
  OutflowParameters p;
  p.drag = DragLaw::kNone;
  const RateEquation eq = BuildRateEquation(p);
  const ClosedFormOutflow cf = ClosedFormOutflow::FromRateEquation(eq);
  const double v_st = cf.StationaryVelocity();
  EXPECT_NEAR(v_st, std::sqrt(eq.A / eq.C_geometric), 1e-12 * v_st);
  EXPECT_NEAR(cf.Velocity(cf.t76()) / v_st, std::tanh(1.0), 1e-12);
  EXPECT_NEAR(cf.TimeToFraction(std::tanh(2.0)), 2.0 * cf.t76(), 1e-12 * cf.t76());
  EXPECT_NEAR(cf.TimeToFraction(std::tanh(3.0)), 3.0 * cf.t76(), 1e-12 * cf.t76());
  // Johanson: v_st = sqrt(g b (1 - b_min/b) / (2 (m+1) tan theta)).
  EXPECT_NEAR(v_st, std::sqrt(9.81 * 0.02 / (4.0 * std::tan(DegToRad(10)))), 1e-12);
  for (double t : {0.01, 0.05, 0.3, 5.0})
    EXPECT_NEAR(cf.Path(t), v_st * cf.t76() * std::log(std::cosh(t / cf.t76())), 1e-12);
}

TEST(ClosedForm, With76PercentIsAboveTanh1WhenDragActs) {
  // models.md: for K > 0, v(t76)/v_st is a little larger than tanh(1).
  const ClosedFormOutflow cf = ClosedFormOutflow::FromRateEquation(BuildRateEquation({}));
  const double ratio = cf.Velocity(cf.t76()) / cf.StationaryVelocity();
  EXPECT_GT(ratio, std::tanh(1.0));
  EXPECT_LT(ratio, 0.80);
}

TEST(ClosedForm, PathIsTheIntegralOfVelocity) {
  // Composite Simpson with 20000 intervals: its error (~1e-13 here) is far below the 1e-10 m
  // tolerance; checks the cancellation-free rearrangement of h(t) for moderate and tiny Q A/K^2.
  for (double Q : {43.4444, 1e-6}) {
    const ClosedFormOutflow cf(9.0, 3.0, Q);
    const double T = 0.4;
    const int n = 20000;
    double sum = cf.Velocity(0) + cf.Velocity(T);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * cf.Velocity(T * i / n);
    EXPECT_NEAR(cf.Path(T), sum * T / n / 3.0, 1e-10) << "Q = " << Q;
  }
  // Long times stay finite and grow like v_st t once stationary (the transient is a constant
  // offset by then): the slope matches v_st to rounding.
  const ClosedFormOutflow cf(9.0, 3.0, 43.4444);
  EXPECT_NEAR((cf.Path(1e4) - cf.Path(1e3)) / 9e3, cf.StationaryVelocity(), 1e-12);
}

TEST(ClosedForm, TimeToFractionInvertsVelocity) {
  const ClosedFormOutflow cf = ClosedFormOutflow::FromRateEquation(BuildRateEquation({}));
  for (double f : {0.01, 0.5, 0.76, 0.99, 0.999999}) {
    const double t = cf.TimeToFraction(f);
    EXPECT_NEAR(cf.Velocity(t), f * cf.StationaryVelocity(), 1e-12) << f;
  }
  EXPECT_THROW(cf.TimeToFraction(1.0), Error);
  EXPECT_THROW(cf.TimeToFraction(0.0), Error);
}

TEST(ClosedForm, MassFlowConeAndWedge) {
  OutflowParameters p;
  OutflowPrediction pred = Predict(p);
  const double rho_b = 1190.0 * 0.6;
  EXPECT_NEAR(pred.mass_flow_st, rho_b * kPi * 0.02 * 0.02 / 4 * pred.v_st, 1e-14);
  p.shape = HopperShape::kWedge;
  p.slot_length = 0.1;
  pred = Predict(p);
  EXPECT_NEAR(pred.mass_flow_st, rho_b * 0.02 * 0.1 * pred.v_st, 1e-14);
  // A wedge (m = 0) has half the convective term of a cone: faster, v_st^2 ~ 1/C.
  EXPECT_NEAR(pred.equation.C_geometric, 2.0 * std::tan(DegToRad(10)) / 0.02, 1e-12);
}

TEST(ClosedForm, BMinAtOrAboveBIsNoDischargeNotAnError) {
  OutflowParameters p;
  p.b_min = p.outlet_width;
  OutflowPrediction pred = Predict(p);
  EXPECT_FALSE(pred.discharges);
  EXPECT_NE(pred.verdict.find("arch"), std::string::npos);
  EXPECT_FALSE(pred.t76.has_value());
  EXPECT_EQ(pred.v_st, 0.0);
  p.b_min = 2.0 * p.outlet_width;
  const auto curve = ComputeOutflowCurve(p, {0.0, 0.1, 1.0});
  for (double v : curve.v) EXPECT_EQ(v, 0.0);
}

TEST(ClosedForm, CounterPressureStopsTheFlow) {
  OutflowParameters p;
  p.pressure_gradient = 1.01 * 9.81 * 1190 * 0.6;  // more than the weight of the bulk
  EXPECT_FALSE(Predict(p).discharges);
  p.pressure_gradient = 0.5 * 9.81 * 1190 * 0.6;  // halves A: same as b_min/b = 0.5
  OutflowParameters q;
  q.b_min = 0.5 * q.outlet_width;
  EXPECT_NEAR(Predict(p).v_st, Predict(q).v_st, 1e-12);
}

TEST(ClosedForm, SwarmFunctionsAndDensityCorrection) {
  OutflowParameters p;
  const double K_default = BuildRateEquation(p).K;
  EXPECT_NEAR(K_default, 9 * 17.1e-6 / (1190 * 0.25e-6 * 0.16), 1e-12);
  p.swarm_function = SwarmFunction::kUnity;
  EXPECT_NEAR(BuildRateEquation(p).K, K_default * 0.40, 1e-12);
  p.swarm_function = SwarmFunction::kInversePorosity;
  p.neglect_fluid_density_in_drag = false;
  EXPECT_NEAR(BuildRateEquation(p).K, K_default * 1190 / (1190 - 1.29), 1e-12);
  p.drag_scale = 2.0;
  EXPECT_NEAR(BuildRateEquation(p).K, 2 * K_default * 1190 / (1190 - 1.29), 1e-12);
}

TEST(ClosedForm, PrescribedT76ReproducesEquationOne) {
  // The paper's use of Eq. (1): t76 and b_min given, K from the particle properties.
  OutflowParameters p;
  p.t76 = 0.08;
  p.b_min = 0.004;
  const auto curve = ComputeOutflowCurve(p, {0.01, 0.1, 0.5});
  const double A = 9.81 * (1 - 0.004 / 0.02);
  const double K = BuildRateEquation(p).K;
  for (std::size_t i = 0; i < curve.t.size(); ++i)
    EXPECT_NEAR(curve.v[i], TomasVelocity(curve.t[i], A, K, 1 / 0.08), 1e-14);
  EXPECT_NEAR(*Predict(p).t76, 0.08, 1e-15);
  p.t76 = 1.0;  // 1/t76 < K: would need a negative convective term
  EXPECT_THROW(Predict(p), InvalidParameters);
}

}  // namespace
}  // namespace silo::tomas
