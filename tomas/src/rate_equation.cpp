#include "silo/tomas/rate_equation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "silo/core/error.hpp"

namespace silo::tomas {

double BulkDensity(const OutflowParameters& p) { return p.particle_density * (1.0 - p.porosity); }

double OutletArea(const OutflowParameters& p) {
  const double b = p.outlet_width;
  return p.shape == HopperShape::kCone ? std::numbers::pi * b * b / 4.0 : b * p.slot_length;
}

RateEquation BuildRateEquation(const OutflowParameters& p) {
  RequireValid(p);
  const DragCoefficients drag = ComputeDragCoefficients(p);
  RateEquation eq;
  eq.A = p.gravity * (1.0 - p.b_min / p.outlet_width) - p.pressure_gradient / BulkDensity(p);
  eq.K = drag.K;
  eq.c15 = drag.c15;
  eq.C_geometric =
      2.0 * (ShapeExponent(p.shape) + 1) * std::tan(p.hopper_half_angle) / p.outlet_width;
  if (p.t76 && eq.A > 0) {
    const double w = 1.0 / *p.t76;
    eq.Q = (w * w - eq.K * eq.K) / eq.A;
    if (eq.Q < 0) {
      throw InvalidParameters("t76 = " + std::to_string(*p.t76) +
                              " s: must be below 1/K = " + std::to_string(1.0 / eq.K) +
                              " s (a longer t76 would need a negative convective term)");
    }
  } else {
    eq.Q = eq.C_geometric + drag.c2;
  }
  return eq;
}

double RateEquation::Rate(double v) const {
  const double a = std::abs(v);
  return A - 2.0 * K * v - c15 * std::sqrt(a) * v - Q * a * v;
}

double RateEquation::RateDerivative(double v) const {
  const double a = std::abs(v);
  return -2.0 * K - 1.5 * c15 * std::sqrt(a) - 2.0 * Q * a;
}

double RateEquation::StationaryVelocity() const {
  if (A <= 0) return 0.0;
  // Upper bound: each drag term alone stops the flow at its own root; the smallest is a bracket.
  double hi = std::numeric_limits<double>::infinity();
  if (K > 0) hi = std::min(hi, A / (2.0 * K));
  if (Q > 0) hi = std::min(hi, std::sqrt(A / Q));
  if (c15 > 0) hi = std::min(hi, std::cbrt(A * A / (c15 * c15)));
  if (!std::isfinite(hi))
    throw NumericalError("StationaryVelocity: no drag and no convective term");
  // f is concave and decreasing on v > 0: Newton from the upper bracket end converges
  // monotonically; bisection guards against rounding.
  double lo = 0.0, v = hi;
  for (int it = 0; it < 200; ++it) {
    const double f = Rate(v);
    if (f > 0)
      lo = v;
    else
      hi = v;
    double next = v - f / RateDerivative(v);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - v) <= 1e-15 * v) return next;
    v = next;
  }
  return v;
}

}  // namespace silo::tomas
