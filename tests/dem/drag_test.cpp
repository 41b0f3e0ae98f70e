// Kaskas drag, Eqs. (7)-(9) of the paper (../shared/reference/paper.md; Kaskas 1970, in Brauer
// 1971): the force and the terminal velocity of a settling sphere from Re ~ 1e-3 to 1e3, each
// against the paper's equations written out here (not the header under test), and the Re -> 0
// (Stokes) limit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "dem_test_util.hpp"
#include "silo/dem/kaskas_drag.hpp"

namespace silo::dem {
namespace {

// Eq. (8) as published, written out here so that the header's multiplied-out form is checked
// against it, not against itself.
double PaperDragCoefficient(double re) { return 24.0 / re + 4.0 / std::sqrt(re) + 0.4; }

// Eq. (7) with v_F = 0 and A_p = pi d^2 / 4, Re by Eq. (9) [N].
double PaperDragForce(double speed, double d, const FluidOptions& f) {
  const double re = f.density * speed * d / f.viscosity;
  return 0.5 * f.density * PaperDragCoefficient(re) * kPi * d * d / 4.0 * speed * speed;
}

// The settling speed where Eq. (7) balances gravity (less buoyancy when asked), by bisection on
// [0, 1e3] m/s: the drag rises monotonically with speed, so the root is unique; 200 halvings
// reach the double's resolution.
double BisectedTerminalVelocity(double d, double rho, double g, const FluidOptions& f) {
  const double volume = kPi * d * d * d / 6.0;
  const double weight = (rho - (f.buoyancy ? f.density : 0.0)) * volume * g;
  double lo = 0.0, hi = 1e3;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (PaperDragForce(mid, d, f) < weight ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(KaskasDrag, CoefficientHasThePublishedTerms) {
  // Eq. (8) by hand: Re = 1: 24 + 4 + 0.4; Re = 100: 0.24 + 0.4 + 0.4; Re = 1e4: 0.0024 + 0.04 +
  // 0.4. Each term dominates at one of these, so a wrong 4/sqrt(Re) or 0.4 term shows; 1e-12 is
  // rounding.
  EXPECT_NEAR(KaskasDragCoefficient(1.0), 28.4, 1e-12);
  EXPECT_NEAR(KaskasDragCoefficient(100.0), 1.04, 1e-12);
  EXPECT_NEAR(KaskasDragCoefficient(1e4), 0.4424, 1e-12);
}

// The multiplied-out force equals rho_F/2 c_D(Re) A_p v^2 of Eq. (7) with Eq. (8), written out
// above: the same algebra in another form, so round-off only (1e-12). The speeds span Re ~ 3e-4
// to 1e3, so each of the three terms dominates somewhere.
TEST(KaskasDrag, ForceMatchesEquations7To9) {
  const FluidOptions air;
  const double d = 0.5e-3;
  for (double v : {1e-5, 1e-2, 1.0, 30.0}) {
    const double expected = PaperDragForce(v, d, air);
    const Vec3 f = KaskasDrag::Force({0, 0, -v}, d, air);
    EXPECT_NEAR(f.z, expected, 1e-12 * expected) << "v = " << v;
    EXPECT_EQ(f.x, 0.0);
  }
  // Re -> 0: finite, zero at rest, and Stokes 3 pi eta d v to first order.
  const Vec3 zero = KaskasDrag::Force({0, 0, 0}, d, air);
  EXPECT_EQ(Norm(zero), 0.0);
  const double v = 1e-9;
  EXPECT_NEAR(KaskasDrag::Force({v, 0, 0}, d, air).x, -3 * kPi * air.viscosity * d * v,
              1e-3 * 3 * kPi * air.viscosity * d * v);
}

double SimulatedTerminalVelocity(double d, double rho, bool buoyancy) {
  MaterialTable t;
  t.Add({"p", 5e7, 0.3, rho}, {});
  SimulationOptions o;
  FluidOptions air;
  air.buoyancy = buoyancy;
  const double vt = KaskasTerminalVelocity(d, rho, 9.81, air);
  const double tau = vt / 9.81;  // relaxation time scale
  o.time_step = tau / 200.0;
  o.drag = true;
  o.fluid = air;
  o.skin = 1e3;              // one sphere, no contacts: the list never needs a rebuild
  o.force_time_step = true;  // contact time bounds do not apply to a lone sphere
  o.max_expected_speed = 10.0;
  Simulation sim(std::move(t), o);
  sim.particles().Add({0, 0, 0}, 0.5 * d, rho, 0);
  sim.Initialize();
  sim.Step(static_cast<std::int64_t>(40 * 200));  // 40 tau: the approach is complete to 1e-12
  return -sim.particles().vz[0];
}

// The simulated sphere and the header's iterated value must both reach the speed where Eq. (7)
// balances gravity, found here by bisection on the paper's equations: the steady state of the ODE
// does not depend on dt, and the bisection is exact to rounding, so tolerance 1e-6.
TEST(KaskasDrag, TerminalVelocityFromStokesToNewton) {
  const FluidOptions air;
  const double rho = 1190.0;
  double re_min = 1e300, re_max = 0.0;
  for (double d : {8e-6, 3e-5, 1e-4, 5e-4, 2e-3, 5e-3}) {
    const double v_expected = BisectedTerminalVelocity(d, rho, 9.81, air);
    const double re = air.density * v_expected * d / air.viscosity;
    re_min = std::min(re_min, re);
    re_max = std::max(re_max, re);
    const double v = SimulatedTerminalVelocity(d, rho, false);
    std::printf("[oracle] d %.3g m Re %.3g: v_t %.6g m/s (bisected %.6g)\n", d, re, v, v_expected);
    EXPECT_NEAR(v, v_expected, 1e-6 * v_expected) << "d = " << d;
    EXPECT_NEAR(KaskasTerminalVelocity(d, rho, 9.81, air), v_expected, 1e-6 * v_expected)
        << "d = " << d;
  }
  EXPECT_LT(re_min, 2e-3);
  EXPECT_GT(re_max, 1e3);
  // With buoyancy the driving density is rho_p - rho_F.
  FluidOptions with_buoyancy;
  with_buoyancy.buoyancy = true;
  const double vb = BisectedTerminalVelocity(5e-4, rho, 9.81, with_buoyancy);
  EXPECT_NEAR(SimulatedTerminalVelocity(5e-4, rho, true), vb, 1e-6 * vb);
  EXPECT_NEAR(KaskasTerminalVelocity(5e-4, rho, 9.81, with_buoyancy), vb, 1e-6 * vb);
  // Stokes limit of the analytic value: v = drho g d^2/(18 eta) within 1 % at Re ~ 1e-3.
  const double d = 8e-6;
  EXPECT_NEAR(KaskasTerminalVelocity(d, rho, 9.81, air), rho * 9.81 * d * d / (18 * air.viscosity),
              0.01 * rho * 9.81 * d * d / (18 * air.viscosity));
}

}  // namespace
}  // namespace silo::dem
