// The TOMAS momentum balance at the outlet as a scalar rate equation (models.md section 1):
//     dv/dt = f(v) = A - 2 K v - c_15 |v|^(1/2) v - Q |v| v,   v(0) = 0
//     A = g (1 - b_min/b) - (dp_a/dH)/rho_b,  rho_b = rho_s (1 - eps)    driving acceleration
//     Q = C + c_2,  C = 2 (m+1) tan(theta) / b                           convective + drag
// If t76 is prescribed (the paper's use of Eq. 1, where t76 is a fitted time parameter), Q is
// instead taken from 1/t76 = sqrt(K^2 + Q A), i.e. Q = (1/t76^2 - K^2)/A. Without the c_15 term
// this is a constant-coefficient Riccati equation with the closed form of ClosedFormOutflow.
#pragma once

#include "silo/tomas/drag_law.hpp"
#include "silo/tomas/outflow_parameters.hpp"

namespace silo::tomas {

struct RateEquation {
  double A = 0;            ///< driving acceleration [m/s^2]; <= 0 means no discharge (arching)
  double K = 0;            ///< linear drag rate [1/s]
  double c15 = 0;          ///< |v|^(1/2) v coefficient [m^(-1/2) s^(-1/2)]
  double Q = 0;            ///< total quadratic coefficient [1/m]
  double C_geometric = 0;  ///< 2 (m+1) tan(theta)/b [1/m]

  bool Discharges() const { return A > 0; }
  bool HasClosedForm() const { return c15 == 0; }
  double Rate(double v) const;            ///< f(v) [m/s^2]
  double RateDerivative(double v) const;  ///< df/dv [1/s]
  /// Root of f(v) = 0 for v > 0 (safeguarded Newton, bracketed); 0 when A <= 0. [m/s]
  double StationaryVelocity() const;
};

/// Builds the rate equation of params (validated first: throws InvalidParameters).
RateEquation BuildRateEquation(const OutflowParameters& params);

/// Bulk density at the outlet rho_s (1 - eps) [kg/m^3].
double BulkDensity(const OutflowParameters& params);
/// Outlet area: pi b^2/4 (cone) or b * slot_length (wedge) [m^2].
double OutletArea(const OutflowParameters& params);

}  // namespace silo::tomas
