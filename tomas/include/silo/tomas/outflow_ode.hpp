// The TOMAS outflow equation solved numerically with SUNDIALS CVODES (BDF, dense Newton with the
// analytic Jacobian), for every drag law including those without a closed form (Kaskas).
//
// State y = (v, h): outflow velocity [m/s] and outflow path h = int v dt [m]. Optional forward
// sensitivities dv/dp and dh/dp for p in {t76 (only when prescribed), b_min, drag_scale}, with a
// user-supplied analytic sensitivity right-hand side (not difference quotients), for calibration.
// Every SUNDIALS return code is checked; a failure throws silo::NumericalError naming the
// SUNDIALS function and its message. SUNDIALS types stay out of this header (PIMPL in the .cpp).
#pragma once

#include <string>
#include <vector>

#include "silo/tomas/outflow_parameters.hpp"
#include "silo/tomas/rate_equation.hpp"

namespace silo::tomas {

struct OdeOptions {
  double relative_tolerance = 1e-10;  ///< CVODE reltol [-]
  /// Absolute tolerances are this times the natural scales v_st and v_st * t_scale [-].
  double absolute_tolerance_factor = 1e-6;
  long max_steps = 500000;     ///< hard cap on internal steps over the whole solve
  bool sensitivities = false;  ///< compute dv/dp, dh/dp (CVODES forward sensitivities)

  bool IsValid(std::string* error) const;
};

struct OdeStatistics {
  long steps = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;
  long error_test_failures = 0;
  long nonlinear_failures = 0;
};

struct OdeSolution {
  std::vector<double> t;  ///< output times [s]
  std::vector<double> v;  ///< velocity [m/s]
  std::vector<double> h;  ///< outflow path [m]
  /// parameter_names[j] is the parameter of dv_dp[j] and dh_dp[j] ("t76" [s], "b_min" [m],
  /// "drag_scale" [-]); dv_dp[j][i] = dv(t_i)/dp_j.
  std::vector<std::string> parameter_names;
  std::vector<std::vector<double>> dv_dp;
  std::vector<std::vector<double>> dh_dp;
  OdeStatistics statistics;
};

class OutflowOde {
 public:
  explicit OutflowOde(OutflowParameters params);  ///< throws InvalidParameters

  const RateEquation& equation() const { return equation_; }
  const OutflowParameters& parameters() const { return params_; }
  /// Names of the sensitivity parameters for these parameters (t76 only when prescribed).
  std::vector<std::string> SensitivityParameters() const;

  /// Solves from v(0) = 0 to each time in `times` (ascending, >= 0). With A <= 0 (arching) the
  /// solution is identically zero and no integration is done.
  OdeSolution Solve(const std::vector<double>& times, const OdeOptions& options = {}) const;

  /// Time at which v first reaches fraction * v_st (CVODE root finding), fraction in (0, 1);
  /// throws NumericalError if not reached before t_max. [s]
  double TimeToFraction(double fraction, double t_max, const OdeOptions& options = {}) const;

 private:
  OutflowParameters params_;
  RateEquation equation_;
};

}  // namespace silo::tomas
