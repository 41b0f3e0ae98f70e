// CVODES solution of the TOMAS outflow equation against the closed form, an independent RK4
// integration (Kaskas drag, no closed form), and finite differences for the sensitivities.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "silo/core/error.hpp"
#include "silo/tomas/closed_form_outflow.hpp"
#include "silo/tomas/outflow_ode.hpp"
#include "silo/tomas/outflow_prediction.hpp"

namespace silo::tomas {
namespace {

struct GridCase {
  const char* name;
  OutflowParameters params;
};

std::vector<GridCase> PhysicalRangeGrid() {
  std::vector<GridCase> cases;
  OutflowParameters p;
  cases.push_back({"paper_case", p});
  for (double d : {1e-6, 3e-6, 30e-6, 5e-3}) {  // K from 8e5 down to 0.03 1/s
    OutflowParameters q = p;
    q.particle_diameter = d;
    cases.push_back({"diameter", q});
  }
  for (double ratio : {0.0, 0.5, 0.99, 0.999999}) {  // b_min -> b: A -> 0
    OutflowParameters q = p;
    q.b_min = ratio * q.outlet_width;
    cases.push_back({"b_min_ratio", q});
  }
  for (double t76 : {1e-5, 1e-3, 0.3}) {  // prescribed t76 down to 1e-5 s
    OutflowParameters q = p;
    q.t76 = t76;
    cases.push_back({"prescribed_t76", q});
  }
  {
    OutflowParameters q = p;
    q.drag = DragLaw::kNone;
    cases.push_back({"drag_free", q});
    q = p;
    q.shape = HopperShape::kWedge;
    q.hopper_half_angle = 1.2;
    cases.push_back({"wide_wedge", q});
    q = p;
    q.drag = DragLaw::kErgun;  // Ergun without c15 term is still a Riccati equation
    cases.push_back({"ergun", q});
    q.particle_diameter = 2e-6;
    cases.push_back({"ergun_fine", q});
    q = p;
    q.outlet_width = 2.0;
    q.hopper_half_angle = 0.02;
    cases.push_back({"large_steep_cone", q});
  }
  return cases;
}

TEST(OutflowOde, MatchesClosedFormTo1e8OverThePhysicalRange) {
  // Times from 1e-3 t76 to 1e3 t76. rtol 1e-11 (atol 1e-12 v_st) keeps the global error below
  // the required 1e-8 relative error at every output, including early times where v ~ A t.
  OdeOptions options;
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance_factor = 1e-12;
  for (const GridCase& c : PhysicalRangeGrid()) {
    const RateEquation eq = BuildRateEquation(c.params);
    const ClosedFormOutflow cf = ClosedFormOutflow::FromRateEquation(eq);
    std::vector<double> times;
    for (int k = -30; k <= 30; ++k) times.push_back(cf.t76() * std::pow(10.0, k / 10.0));
    const OdeSolution sol = OutflowOde(c.params).Solve(times, options);
    double worst_v = 0, worst_h = 0;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const double v = cf.Velocity(times[i]);
      const double h = cf.Path(times[i]);
      worst_v = std::max(worst_v, std::abs(sol.v[i] - v) / v);
      worst_h = std::max(worst_h, std::abs(sol.h[i] - h) / h);
    }
    EXPECT_LT(worst_v, 1e-8) << c.name << " K = " << eq.K << " t76 = " << cf.t76();
    EXPECT_LT(worst_h, 1e-8) << c.name;
    EXPECT_LT(sol.statistics.steps, 20000) << c.name;
    std::cout << "[ steps  ] " << c.name << ": K = " << eq.K << " 1/s, t76 = " << cf.t76()
              << " s, CVODE steps " << sol.statistics.steps << ", rhs "
              << sol.statistics.rhs_evaluations << ", worst rel. error v " << worst_v << ", h "
              << worst_h << "\n";
  }
}

TEST(OutflowOde, ArchingGivesZeroWithoutIntegration) {
  OutflowParameters p;
  p.b_min = 1.5 * p.outlet_width;
  const OdeSolution sol = OutflowOde(p).Solve({0.0, 0.1, 10.0});
  for (double v : sol.v) EXPECT_EQ(v, 0.0);
  EXPECT_EQ(sol.statistics.steps, 0);
}

// Classical RK4 with a fixed step, as an independent reference for laws without closed form.
double Rk4Velocity(const RateEquation& eq, double t_end, int steps) {
  double v = 0;
  const double h = t_end / steps;
  for (int i = 0; i < steps; ++i) {
    const double k1 = eq.Rate(v);
    const double k2 = eq.Rate(v + 0.5 * h * k1);
    const double k3 = eq.Rate(v + 0.5 * h * k2);
    const double k4 = eq.Rate(v + h * k3);
    v += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return v;
}

TEST(OutflowOde, KaskasDragAgreesWithRk4AndItsStationaryRoot) {
  // RK4 with 2e5 steps over 0.3 s has an error ~1e-12 (its h^4 term; the |v|^1.5 term is smooth
  // for v > 0 and only its second derivative is singular at v = 0, which costs accuracy of the
  // first step only). Tolerance 1e-8 relative.
  OutflowParameters p;
  p.drag = DragLaw::kKaskas;
  const OutflowOde ode(p);
  OdeOptions options;
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance_factor = 1e-12;
  const std::vector<double> times = {0.01, 0.05, 0.1, 0.3};
  const OdeSolution sol = ode.Solve(times, options);
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double ref = Rk4Velocity(ode.equation(), times[i], 200000);
    EXPECT_NEAR(sol.v[i], ref, 1e-8 * ref) << times[i];
  }
  const double v_st = ode.equation().StationaryVelocity();
  EXPECT_NEAR(ode.equation().Rate(v_st), 0.0, 1e-12);
  const OdeSolution late = ode.Solve({5.0}, options);
  EXPECT_NEAR(late.v[0], v_st, 1e-9 * v_st);
  // The Kaskas drag of fine particles in air is nearly the laminar law with B = 1: its Stokes
  // part is K = 9 eta/(rho_s d^2), the same as laminar with the unity swarm function and eps = 1.
  EXPECT_NEAR(ode.equation().K, 9 * 17.1e-6 / (1190 * 0.25e-6), 1e-12);
}

TEST(OutflowOde, KaskasInTheStokesLimitIsTheClosedForm) {
  // With a vanishing fluid density (Re -> 0) the Kaskas drag is pure Stokes drag: the ODE must
  // reproduce the closed form with K = 9 eta/(rho_s d^2) (no division by zero at v = 0).
  OutflowParameters p;
  p.drag = DragLaw::kKaskas;
  p.fluid_density = 1e-14;
  const OutflowOde ode(p);
  const ClosedFormOutflow cf(ode.equation().A, ode.equation().K, ode.equation().C_geometric);
  OdeOptions options;
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance_factor = 1e-12;
  const OdeSolution sol = ode.Solve({0.001, 0.05, 0.5}, options);
  for (std::size_t i = 0; i < sol.t.size(); ++i)
    EXPECT_NEAR(sol.v[i], cf.Velocity(sol.t[i]), 1e-7 * cf.Velocity(sol.t[i]));
}

TEST(OutflowOde, TimeToFractionByRootFindingMatchesClosedForm) {
  OutflowParameters p;
  const ClosedFormOutflow cf = ClosedFormOutflow::FromRateEquation(BuildRateEquation(p));
  OdeOptions options;
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance_factor = 1e-12;
  for (double f : {0.1, 0.7616, 0.99})
    EXPECT_NEAR(OutflowOde(p).TimeToFraction(f, 1.0, options), cf.TimeToFraction(f),
                1e-8 * cf.TimeToFraction(f));
  EXPECT_THROW(OutflowOde(p).TimeToFraction(0.99, 1e-4, options), NumericalError);
  p.drag = DragLaw::kKaskas;
  const OutflowPrediction pred = Predict(p);
  const OdeSolution sol = OutflowOde(p).Solve({*pred.t76}, options);
  EXPECT_NEAR(sol.v[0], std::tanh(1.0) * pred.v_st, 1e-8);
}

// Central finite difference of v(t) with respect to one parameter.
double FiniteDifference(OutflowParameters p, const std::string& name, double t, double rel_step) {
  auto solve = [&](double delta) {
    OutflowParameters q = p;
    if (name == "t76") q.t76 = *p.t76 + delta;
    if (name == "b_min") q.b_min = p.b_min + delta;
    if (name == "drag_scale") q.drag_scale = p.drag_scale + delta;
    OdeOptions o;
    o.relative_tolerance = 1e-12;
    o.absolute_tolerance_factor = 1e-13;
    return OutflowOde(q).Solve({t}, o).v[0];
  };
  double scale = name == "t76" ? *p.t76 : name == "b_min" ? p.outlet_width : 1.0;
  const double h = rel_step * scale;
  return (solve(h) - solve(-h)) / (2 * h);
}

TEST(OutflowOde, SensitivitiesMatchCentralFiniteDifferences) {
  // Step 1e-4 of the parameter scale: truncation error ~1e-8 relative, ODE noise at rtol 1e-12
  // divided by the step ~1e-8; tolerance 1e-5 relative (or 1e-9 absolute near zero).
  std::vector<std::pair<const char*, OutflowParameters>> cases;
  OutflowParameters p;
  p.b_min = 0.002;
  cases.push_back({"laminar_predicted", p});
  OutflowParameters q = p;
  q.t76 = 0.06;
  cases.push_back({"laminar_prescribed_t76", q});
  q = p;
  q.drag = DragLaw::kKaskas;
  cases.push_back({"kaskas", q});
  q.t76 = 0.07;
  cases.push_back({"kaskas_prescribed_t76", q});
  q = p;
  q.drag = DragLaw::kErgun;
  cases.push_back({"ergun", q});
  for (const auto& [label, params] : cases) {
    const OutflowOde ode(params);
    OdeOptions options;
    options.relative_tolerance = 1e-10;
    options.absolute_tolerance_factor = 1e-12;
    options.sensitivities = true;
    const std::vector<double> times = {0.01, 0.05, 0.2};
    const OdeSolution sol = ode.Solve(times, options);
    ASSERT_EQ(sol.parameter_names, ode.SensitivityParameters());
    for (std::size_t j = 0; j < sol.parameter_names.size(); ++j) {
      for (std::size_t i = 0; i < times.size(); ++i) {
        const double fd = FiniteDifference(params, sol.parameter_names[j], times[i], 1e-4);
        EXPECT_NEAR(sol.dv_dp[j][i], fd, 1e-5 * std::abs(fd) + 1e-9)
            << label << " d v / d " << sol.parameter_names[j] << " at t = " << times[i];
      }
    }
  }
}

TEST(OutflowOde, PrescribedT76SensitivityMatchesClosedFormDerivative) {
  // d v/d t76 of Eq. (1) (A and K fixed) by a symmetric difference of the closed form itself,
  // whose truncation and rounding error at a step of 1e-6 t76 is ~1e-10: tolerance 1e-7 relative.
  OutflowParameters p;
  p.t76 = 0.05;
  p.b_min = 0.003;
  OdeOptions options;
  options.relative_tolerance = 1e-11;
  options.absolute_tolerance_factor = 1e-12;
  options.sensitivities = true;
  const OdeSolution sol = OutflowOde(p).Solve({0.02, 0.1}, options);
  const double A = BuildRateEquation(p).A, K = BuildRateEquation(p).K;
  for (std::size_t i = 0; i < sol.t.size(); ++i) {
    const double h = 1e-6 * 0.05;
    const double fd = (TomasVelocity(sol.t[i], A, K, 1 / (0.05 + h)) -
                       TomasVelocity(sol.t[i], A, K, 1 / (0.05 - h))) /
                      (2 * h);
    EXPECT_NEAR(sol.dv_dp[0][i], fd, 1e-7 * std::abs(fd));
  }
}

TEST(OutflowOde, RejectsBadOptionsAndTimes) {
  OdeOptions o;
  std::string msg;
  EXPECT_TRUE(o.IsValid(&msg));
  o.relative_tolerance = 0;
  EXPECT_FALSE(o.IsValid(&msg));
  EXPECT_NE(msg.find("relative_tolerance"), std::string::npos);
  const OutflowOde ode(OutflowParameters{});
  EXPECT_THROW(ode.Solve({0.2, 0.1}), Error);
  EXPECT_THROW(ode.Solve({-1.0}), Error);
  o = OdeOptions{};
  o.max_steps = 3;
  EXPECT_THROW(ode.Solve({10.0}, o), NumericalError);
}

}  // namespace
}  // namespace silo::tomas
