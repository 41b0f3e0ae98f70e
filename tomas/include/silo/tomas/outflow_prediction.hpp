// What the TOMAS model predicts for one set of parameters, in the terms an engineer reads:
// stationary velocity and mass flow, t76, b_min/b, the drag-free (Johanson) velocity, and the
// verdict (discharges, or no discharge because b_min >= b / the counter-pressure is too high).
// The closed form is used where it exists (drag none, laminar, ergun); the Kaskas drag is solved
// with CVODES. For the Kaskas drag, t76 is defined as the time at which v = tanh(1) v_st, which is
// the closed form's t76 exactly when K = 0.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "silo/tomas/outflow_ode.hpp"
#include "silo/tomas/outflow_parameters.hpp"
#include "silo/tomas/rate_equation.hpp"

namespace silo::tomas {

struct OutflowPrediction {
  bool discharges = false;
  std::string verdict;  ///< "discharges" or a sentence saying why not
  RateEquation equation;
  bool closed_form = false;   ///< true if Eq. (1) applies (no Kaskas |v|^1.5 term)
  double b_min_over_b = 0;    ///< [-]
  double v_st = 0;            ///< stationary outflow velocity [m/s]
  double v_st_drag_free = 0;  ///< sqrt(A/C): Johanson's velocity with the cohesion factor [m/s]
  std::optional<double> t76;  ///< [s]; absent when there is no discharge
  double bulk_density = 0;    ///< rho_s (1 - eps) [kg/m^3]
  double outlet_area = 0;     ///< [m^2] (wedge: b * slot_length)
  double mass_flow_st = 0;    ///< rho_b A_outlet v_st [kg/s]
};

OutflowPrediction Predict(const OutflowParameters& params);

/// v(t), h(t) and mass flow at the given times (ascending, >= 0), by the closed form where it
/// exists, otherwise CVODES.
struct OutflowCurve {
  std::vector<double> t, v, h, mass_flow;  ///< [s], [m/s], [m], [kg/s]
  std::string method;                      ///< "closed_form" or "cvodes"
  OdeStatistics statistics;                ///< CVODES statistics (zeros for the closed form)
};
OutflowCurve ComputeOutflowCurve(const OutflowParameters& params, const std::vector<double>& times,
                                 const OdeOptions& options = {});

/// Time at which v reaches fraction * v_st, fraction in (0, 1). [s]
double TimeToFraction(const OutflowParameters& params, double fraction);

}  // namespace silo::tomas
