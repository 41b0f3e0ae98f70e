// Closed-form solution of the TOMAS outflow equation (the paper's Eq. 1; models.md section 1):
//     dv/dt = A - 2 K v - Q v^2, v(0) = 0
//     v(t)  = A tanh(t/t76) / (K tanh(t/t76) + 1/t76),  1/t76 = sqrt(K^2 + Q A)
//     v_st  = A / (K + 1/t76)
//     h(t)  = (1/Q) [ln(cosh(t/t76) + K t76 sinh(t/t76)) - K t]          (outflow path, derived)
// h is evaluated in a rearranged form that is free of cancellation for large t and for Q A << K^2.
// With K = 0 this is Johanson's v_st tanh(t/t76). "76 %" is tanh(1) exactly only for K = 0.
// A <= 0 means no discharge: every velocity is 0.
#pragma once

#include <cmath>

#include "silo/tomas/rate_equation.hpp"

namespace silo::tomas {

/// Eq. (1) of the paper as a template, so that Ceres' Jets can differentiate it.
/// t [s], A [m/s^2], K [1/s], inv_t76 = 1/t76 [1/s]; returns v [m/s].
template <class T>
T TomasVelocity(const T& t, const T& A, const T& K, const T& inv_t76) {
  using std::tanh;
  const T th = tanh(t * inv_t76);
  return A * th / (K * th + inv_t76);
}

class ClosedFormOutflow {
 public:
  /// A [m/s^2], K [1/s] >= 0, Q [1/m] >= 0, not both K and Q zero.
  ClosedFormOutflow(double A, double K, double Q);
  /// Throws silo::Error if the equation has a c_15 term (Kaskas drag): use OutflowOde.
  static ClosedFormOutflow FromRateEquation(const RateEquation& eq);

  bool Discharges() const { return A_ > 0; }
  double t76() const { return 1.0 / w_; }  ///< [s]
  double StationaryVelocity() const;       ///< v_st [m/s]
  double Velocity(double t) const;         ///< v(t) [m/s]
  double Acceleration(double t) const;     ///< dv/dt [m/s^2]
  double Path(double t) const;             ///< h(t) = int_0^t v [m]
  /// Time at which v = fraction * v_st, fraction in (0, 1). [s]
  double TimeToFraction(double fraction) const;

 private:
  double A_, K_, Q_, w_;
};

}  // namespace silo::tomas
