#include "silo/tomas/outflow_prediction.hpp"

#include <cmath>

#include "silo/tomas/closed_form_outflow.hpp"

namespace silo::tomas {

namespace {
// The Kaskas t76 is found by root finding within this many relaxation times.
constexpr double kRootSearchHorizon = 100.0;
}  // namespace

OutflowPrediction Predict(const OutflowParameters& params) {
  OutflowPrediction p;
  p.equation = BuildRateEquation(params);
  const RateEquation& eq = p.equation;
  p.closed_form = eq.HasClosedForm();
  p.b_min_over_b = params.b_min / params.outlet_width;
  p.bulk_density = BulkDensity(params);
  p.outlet_area = OutletArea(params);
  p.discharges = eq.Discharges();
  if (!p.discharges) {
    p.verdict =
        params.b_min >= params.outlet_width
            ? "no discharge: b_min >= b, the outlet is bridged by a stable cohesive arch"
            : "no discharge: the applied counter-pressure gradient exceeds the weight of the bulk";
    return p;
  }
  p.verdict = "discharges";
  p.v_st_drag_free = std::sqrt(eq.A / eq.C_geometric);
  if (p.closed_form) {
    const ClosedFormOutflow cf = ClosedFormOutflow::FromRateEquation(eq);
    p.v_st = cf.StationaryVelocity();
    p.t76 = cf.t76();
  } else {
    p.v_st = eq.StationaryVelocity();
    const double relax = 1.0 / -eq.RateDerivative(p.v_st);
    p.t76 = OutflowOde(params).TimeToFraction(std::tanh(1.0), kRootSearchHorizon * relax);
  }
  p.mass_flow_st = p.bulk_density * p.outlet_area * p.v_st;
  return p;
}

OutflowCurve ComputeOutflowCurve(const OutflowParameters& params, const std::vector<double>& times,
                                 const OdeOptions& options) {
  OutflowCurve curve;
  const RateEquation eq = BuildRateEquation(params);
  curve.t = times;
  if (eq.HasClosedForm()) {
    curve.method = "closed_form";
    const ClosedFormOutflow cf = ClosedFormOutflow::FromRateEquation(eq);
    for (double t : times) {
      curve.v.push_back(cf.Velocity(t));
      curve.h.push_back(cf.Path(t));
    }
  } else {
    curve.method = "cvodes";
    OdeSolution sol = OutflowOde(params).Solve(times, options);
    curve.v = std::move(sol.v);
    curve.h = std::move(sol.h);
    curve.statistics = sol.statistics;
  }
  const double rate = BulkDensity(params) * OutletArea(params);
  for (double v : curve.v) curve.mass_flow.push_back(rate * v);
  return curve;
}

double TimeToFraction(const OutflowParameters& params, double fraction) {
  const RateEquation eq = BuildRateEquation(params);
  if (eq.HasClosedForm()) return ClosedFormOutflow::FromRateEquation(eq).TimeToFraction(fraction);
  const double relax = 1.0 / -eq.RateDerivative(eq.StationaryVelocity());
  return OutflowOde(params).TimeToFraction(fraction, kRootSearchHorizon * relax);
}

}  // namespace silo::tomas
