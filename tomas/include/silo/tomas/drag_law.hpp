// Gas drag on the outflowing bulk, as a deceleration a_d(v) [m/s^2] of the solids moving at v
// through air at rest. Every law of the toolkit has the form
//     a_d(v) = 2 K v + c_15 |v|^(1/2) v + c_2 |v| v
// so one right-hand side serves them all:
//   laminar  K = 9 eta B(eps) / (rho d^2 eps)          (Tomas; the paper's Eq. 1 with "g" read
//            as "9": the printed g eta/(rho_s d^2 eps^2) has units m/s^3, not 1/s; models.md s. 1)
//   kaskas   per-particle drag of the paper's Eqs. (7)-(9), F = rho_f/2 c_D A_p v^2 with
//            c_D = 24/Re + 4/sqrt(Re) + 0.4, divided by the particle mass. Expanded in v it is
//            K = 9 eta/(rho_s d^2), c_15 = 3 sqrt(rho_f eta)/(rho_s d^1.5), c_2 = 0.3 rho_f/(rho_s
//            d), finite as Re -> 0 (no division by v).
//   ergun    bed drag of air percolating the moving bed, Ergun (1952): dp/dH = a eta (1-eps)^2/
//            (eps^3 d^2) U + b rho_f (1-eps)/(eps^3 d) U^2 with superficial slip U = eps v, per
//            unit solids mass rho_s (1 - eps): K = a eta (1-eps)/(2 rho_s eps^2 d^2), c_2 = b
//            rho_f/ (rho_s eps d). a = 150, b = 1.75 by default; b = 0 is Darcy/Kozeny flow.
// All coefficients are multiplied by drag_scale.
#pragma once

#include "silo/tomas/outflow_parameters.hpp"

namespace silo::tomas {

struct DragCoefficients {
  double K = 0;    ///< linear drag rate [1/s] (a_d = 2 K v at small v)
  double c15 = 0;  ///< coefficient of |v|^(1/2) v [m^(-1/2) s^(-1/2)]
  double c2 = 0;   ///< coefficient of |v| v [1/m]
};

/// Drag coefficients of params.drag for params, scaled by params.drag_scale.
DragCoefficients ComputeDragCoefficients(const OutflowParameters& params);

/// Swarm function B(eps) [-] (see SwarmFunction).
double SwarmFunctionValue(SwarmFunction swarm, double porosity);

/// Kaskas drag coefficient c_D(Re) = 24/Re + 4/sqrt(Re) + 0.4 (paper Eq. 8), Re > 0.
double KaskasDragCoefficient(double reynolds);

}  // namespace silo::tomas
