// Fitting the TOMAS outflow model to an outflow curve v(t) with Ceres (issue 6; the paper compares
// DEM and Eq. (1) by eye, this makes it quantitative).
//
// Fitted: t76 and b_min (b fixed), optionally the drag through drag_scale (K = drag_scale K_0).
// The model is Eq. (1) with t76 prescribed (closed form, automatic derivatives), or for the Kaskas
// drag the ODE with CVODES sensitivities. Bounds 0 <= b_min < b, t76 > 0; the parameters are
// scaled to O(1). Residuals are weighted by the noise of the data (a sigma column, or a robust
// estimate from the curve itself); a robust loss (Huber, Cauchy, soft-L1) tames the agglomerate
// bursts of strongly cohesive runs. Standard errors and correlations come from Ceres' covariance,
// scaled by the reduced chi^2 when the noise was estimated.
//
// Degenerate data are refused with a CalibrationError that says why, never a fake fit: a curve
// with no outflow (arching), too few points, or a curve that does not become stationary within
// the window (t_end < 2 t76: t76 and b_min are then not separately identifiable).
#pragma once

#include <string>
#include <vector>

#include "silo/calibration/outflow_curve.hpp"
#include "silo/core/error.hpp"
#include "silo/tomas/outflow_parameters.hpp"

namespace silo::calibration {

class CalibrationError : public Error {
 public:
  using Error::Error;
};

enum class RobustLoss { kNone, kHuber, kCauchy, kSoftL1 };
std::string ToString(RobustLoss loss);
std::optional<RobustLoss> ParseRobustLoss(const std::string& name);

struct TomasFitOptions {
  bool fit_t76 = true;
  bool fit_b_min = true;
  bool fit_drag_scale = false;  ///< fit K through drag_scale
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 2.0;     ///< robust loss scale in units of sigma [-]
  double initial_t76 = 0.0;    ///< [s]; 0: predicted from geometry and drag
  double initial_b_min = 0.0;  ///< [m]
  int max_iterations = 200;
  /// Required window length in units of the fitted t76 for the curve to count as stationary [-].
  double min_window_over_t76 = 2.0;

  bool IsValid(std::string* error) const;
};

struct TomasFitResult {
  std::vector<std::string> names;  ///< fitted parameters: "t76" [s], "b_min" [m], "drag_scale" [-]
  double t76 = 0, t76_stderr = 0;  ///< [s]
  double b_min = 0, b_min_stderr = 0;            ///< [m]
  double drag_scale = 1, drag_scale_stderr = 0;  ///< [-]
  double drag_rate_K = 0;                        ///< K at the fitted drag_scale [1/s]
  std::vector<std::vector<double>> correlation;  ///< between `names`, [-]
  double v_st = 0;                               ///< stationary velocity of the fitted curve [m/s]
  double t76_predicted = 0;                      ///< 1/sqrt(K^2 + C A) at the fitted b_min [s]
  double rms = 0;                                ///< sqrt(mean (v_fit - v)^2) [m/s]
  double r2 = 0;                                 ///< coefficient of determination [-]
  double noise_sigma = 0;  ///< noise used to weight (median if per point) [m/s]
  bool noise_estimated = true;
  int points = 0;
  int iterations = 0;
  bool converged = false;
  std::string ceres_summary;        ///< Ceres' BriefReport
  std::vector<double> t, v, v_fit;  ///< the data and the fitted curve at the data times
};

/// Fits `data` with the fixed parameters of `base` (geometry, particles, fluid, drag law).
TomasFitResult FitTomas(const OutflowCurveData& data, const tomas::OutflowParameters& base,
                        const TomasFitOptions& options = {});

}  // namespace silo::calibration
