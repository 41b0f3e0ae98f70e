#include "silo/calibration/tomas_fit.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "silo/core/validation.hpp"
#include "silo/tomas/closed_form_outflow.hpp"
#include "silo/tomas/drag_law.hpp"
#include "silo/tomas/outflow_prediction.hpp"
#include "silo/tomas/rate_equation.hpp"
#include "tomas_residuals.hpp"

namespace silo::calibration {

std::string ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
    case RobustLoss::kSoftL1:
      return "soft_l1";
  }
  return "?";
}

std::optional<RobustLoss> ParseRobustLoss(const std::string& name) {
  for (RobustLoss l :
       {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy, RobustLoss::kSoftL1})
    if (ToString(l) == name) return l;
  return std::nullopt;
}

bool TomasFitOptions::IsValid(std::string* error) const {
  return Check(error, fit_t76 || fit_b_min || fit_drag_scale, "fit", 0,
               "at least one of t76, b_min, drag_scale must be fitted") &&
         Check(error, loss_scale > 0, "loss_scale", loss_scale,
               "must be > 0 (in units of sigma)") &&
         Check(error, initial_t76 >= 0, "initial_t76", initial_t76,
               "must be >= 0 [s] (0: predicted)") &&
         Check(error, initial_b_min >= 0, "initial_b_min", initial_b_min, "must be >= 0 [m]") &&
         Check(error, max_iterations > 0, "max_iterations", max_iterations, "must be > 0") &&
         Check(error, min_window_over_t76 > 0, "min_window_over_t76", min_window_over_t76,
               "must be > 0");
}

namespace {

std::unique_ptr<ceres::LossFunction> MakeLoss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kNone:
      return nullptr;
    case RobustLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
    case RobustLoss::kSoftL1:
      return std::make_unique<ceres::SoftLOneLoss>(scale);
  }
  return nullptr;
}

void CheckData(const OutflowCurveData& data, int fitted, const tomas::OutflowParameters& base) {
  const int n = static_cast<int>(data.t.size());
  if (n < fitted + 3)
    throw CalibrationError(data.source + ": " + std::to_string(n) +
                           " points in the window; a fit of " + std::to_string(fitted) +
                           " parameters needs at least " + std::to_string(fitted + 3));
  const double v_max = *std::max_element(data.v.begin(), data.v.end());
  const double noise = EstimateNoise(data.v);
  // Johanson's drag-free velocity of the open outlet sets the scale of a real outflow.
  const double v_johanson =
      std::sqrt(base.gravity * base.outlet_width /
                (2.0 * (tomas::ShapeExponent(base.shape) + 1) * std::tan(base.hopper_half_angle)));
  if (!(v_max > 0) || v_max <= 3.0 * noise || v_max < 0.01 * v_johanson) {
    throw CalibrationError(
        data.source + ": the curve shows no outflow (max v = " + std::to_string(v_max) +
        " m/s, within the noise): the hopper arched (b_min >= b); nothing to fit");
  }
}

}  // namespace

namespace {

// Noise per point: the data's if given, else a robust estimate from the curve, guarded against a
// noise-free curve; records the median and whether it was estimated.
std::vector<double> NoisePerPoint(const OutflowCurveData& data, TomasFitResult& result) {
  std::vector<double> sigma = data.sigma;
  result.noise_estimated = sigma.empty();
  if (sigma.empty()) {
    const double v_max = *std::max_element(data.v.begin(), data.v.end());
    sigma.assign(data.t.size(), std::max(EstimateNoise(data.v), 1e-9 * v_max));
  }
  std::vector<double> s = sigma;
  std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
  result.noise_sigma = s[s.size() / 2];
  return sigma;
}

// The fixed constants of the model and the scaled starting point (t76 in units of its start, b_min
// in units of the outlet): parameters of order one for Ceres.
struct FitStart {
  detail::ModelConstants c;
  double x_t76 = 1, x_bmin = 0, x_drag = 1;
  bool closed_form = true;
};

FitStart MakeStart(const tomas::OutflowParameters& base, const TomasFitOptions& options) {
  FitStart f;
  tomas::OutflowParameters unit = base;
  unit.drag_scale = 1.0;
  unit.t76.reset();
  f.c.outlet_width = base.outlet_width;
  f.c.gravity = base.gravity;
  f.c.pressure_term = base.pressure_gradient / tomas::BulkDensity(base);
  f.c.unit_drag_K = tomas::ComputeDragCoefficients(unit).K;
  tomas::OutflowParameters start = base;
  start.t76.reset();
  start.b_min = std::min(options.initial_b_min, 0.9 * base.outlet_width);
  f.c.t76_scale =
      options.initial_t76 > 0 ? options.initial_t76 : tomas::Predict(start).t76.value_or(0.05);
  f.x_bmin = start.b_min / base.outlet_width;
  f.x_drag = base.drag_scale;
  f.closed_form = tomas::BuildRateEquation(unit).HasClosedForm();
  return f;
}

// The fitted curve, v_st, rms and R^2 (unweighted, in m/s), and t76 predicted at the fitted b_min.
void AddFittedCurve(TomasFitResult& result, const OutflowCurveData& data,
                    const tomas::OutflowParameters& base, const FitStart& f) {
  tomas::OutflowParameters fit = base;
  fit.t76 = result.t76;
  fit.b_min = result.b_min;
  fit.drag_scale = result.drag_scale;
  result.t = data.t;
  result.v = data.v;
  if (f.closed_form) {
    const double A = f.c.gravity * (1.0 - f.x_bmin) - f.c.pressure_term;
    for (double t : data.t)
      result.v_fit.push_back(tomas::TomasVelocity(t, A, result.drag_rate_K, 1.0 / result.t76));
    result.v_st = A / (result.drag_rate_K + 1.0 / result.t76);
  } else {
    result.v_fit = tomas::OutflowOde(fit).Solve(data.t).v;
    result.v_st = tomas::BuildRateEquation(fit).StationaryVelocity();
  }
  const std::size_t n = data.t.size();
  const double mean = std::accumulate(data.v.begin(), data.v.end(), 0.0) / double(n);
  double ss_res = 0, ss_tot = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ss_res += (result.v_fit[i] - data.v[i]) * (result.v_fit[i] - data.v[i]);
    ss_tot += (data.v[i] - mean) * (data.v[i] - mean);
  }
  result.rms = std::sqrt(ss_res / double(n));
  result.r2 = ss_tot > 0 ? 1.0 - ss_res / ss_tot : 0.0;
  result.points = static_cast<int>(n);
  tomas::OutflowParameters predicted = fit;
  predicted.t76.reset();
  if (tomas::BuildRateEquation(predicted).Discharges())
    result.t76_predicted = tomas::Predict(predicted).t76.value_or(0.0);
}

// Standard errors and correlations of the fitted blocks from Ceres' covariance (scaled by the
// reduced chi^2 when the noise was estimated from the curve).
void AddCovariance(TomasFitResult& result, ceres::Problem& problem, const TomasFitOptions& options,
                   FitStart& f, const OutflowCurveData& data, double final_cost) {
  std::vector<double*> blocks;
  std::vector<double> block_scale;
  if (options.fit_t76) {
    blocks.push_back(&f.x_t76);
    result.names.push_back("t76");
    block_scale.push_back(f.c.t76_scale);
  }
  if (options.fit_b_min) {
    blocks.push_back(&f.x_bmin);
    result.names.push_back("b_min");
    block_scale.push_back(f.c.outlet_width);
  }
  if (options.fit_drag_scale) {
    blocks.push_back(&f.x_drag);
    result.names.push_back("drag_scale");
    block_scale.push_back(1.0);
  }
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = -1;  // pseudo-inverse: report, don't fail, on a singular Jacobian
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (double* a : blocks)
    for (double* b : blocks) pairs.emplace_back(a, b);
  if (!covariance.Compute(pairs, &problem))
    throw CalibrationError(data.source +
                           ": the covariance of the fit could not be computed "
                           "(parameters not identifiable from this curve)");
  const int dof = std::max(1, static_cast<int>(data.t.size()) - static_cast<int>(blocks.size()));
  const double chi2_scale = result.noise_estimated ? 2.0 * final_cost / dof : 1.0;
  const std::size_t p = blocks.size();
  std::vector<std::vector<double>> cov(p, std::vector<double>(p));
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b) {
      double value = 0;
      covariance.GetCovarianceBlock(blocks[a], blocks[b], &value);
      cov[a][b] = value * chi2_scale * block_scale[a] * block_scale[b];
    }
  for (std::size_t a = 0; a < p; ++a) {
    if (!(cov[a][a] > 0) || !std::isfinite(cov[a][a]))
      throw CalibrationError(data.source + ": " + result.names[a] +
                             " is not identifiable from this curve (zero or undefined variance)");
  }
  result.correlation.assign(p, std::vector<double>(p, 0.0));
  for (std::size_t a = 0; a < p; ++a)
    for (std::size_t b = 0; b < p; ++b)
      result.correlation[a][b] = cov[a][b] / std::sqrt(cov[a][a] * cov[b][b]);
  for (std::size_t a = 0; a < p; ++a) {
    const double se = std::sqrt(cov[a][a]);
    if (result.names[a] == "t76") result.t76_stderr = se;
    if (result.names[a] == "b_min") result.b_min_stderr = se;
    if (result.names[a] == "drag_scale") result.drag_scale_stderr = se;
  }
}

}  // namespace

TomasFitResult FitTomas(const OutflowCurveData& data, const tomas::OutflowParameters& base,
                        const TomasFitOptions& options) {
  RequireValid(options);
  RequireValid(base);
  const int fitted = int(options.fit_t76) + int(options.fit_b_min) + int(options.fit_drag_scale);
  CheckData(data, fitted, base);
  TomasFitResult result;
  const std::vector<double> sigma = NoisePerPoint(data, result);
  FitStart f = MakeStart(base, options);

  // One residual per point, closed form (Eq. 1) where the drag law has one, else the CVODES curve.
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  const auto loss = MakeLoss(options.loss, options.loss_scale);
  std::shared_ptr<detail::OdeCurveCache> cache;
  if (!f.closed_form) cache = std::make_shared<detail::OdeCurveCache>(base, data.t, f.c);
  for (std::size_t i = 0; i < data.t.size(); ++i) {
    ceres::CostFunction* cost =
        f.closed_form ? detail::ClosedFormResidual::Create(f.c, data.t[i], data.v[i], sigma[i])
                      : new detail::OdeResidual(cache, i, data.v[i], sigma[i]);
    problem.AddResidualBlock(cost, loss.get(), &f.x_t76, &f.x_bmin, &f.x_drag);
  }
  problem.SetParameterLowerBound(&f.x_t76, 0, 1e-6);
  problem.SetParameterLowerBound(&f.x_bmin, 0, 0.0);
  problem.SetParameterUpperBound(&f.x_bmin, 0, 0.999);
  problem.SetParameterLowerBound(&f.x_drag, 0, 0.0);
  if (!options.fit_t76) problem.SetParameterBlockConstant(&f.x_t76);
  if (!options.fit_b_min) problem.SetParameterBlockConstant(&f.x_bmin);
  if (!options.fit_drag_scale) problem.SetParameterBlockConstant(&f.x_drag);

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = 1e-12;
  solver_options.parameter_tolerance = 1e-12;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.num_threads = 1;  // the ODE cache is shared between residual blocks
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.ceres_summary = summary.BriefReport();
  result.iterations = static_cast<int>(summary.iterations.size()) - 1;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  if (!summary.IsSolutionUsable())
    throw CalibrationError(data.source + ": Ceres found no usable solution: " + summary.message);
  result.t76 = f.x_t76 * f.c.t76_scale;
  result.b_min = f.x_bmin * f.c.outlet_width;
  result.drag_scale = f.x_drag;
  result.drag_rate_K = f.x_drag * f.c.unit_drag_K;

  AddFittedCurve(result, data, base, f);
  const double window = data.t.back() - data.t.front();
  if (options.fit_t76 && window < options.min_window_over_t76 * result.t76) {
    throw CalibrationError(
        data.source + ": the curve does not become stationary within the window (length " +
        std::to_string(window) + " s < " + std::to_string(options.min_window_over_t76) +
        " x fitted t76 = " + std::to_string(result.t76) +
        " s): t76 and b_min are not identifiable; extend the run or the window");
  }
  AddCovariance(result, problem, options, f, data, summary.final_cost);
  return result;
}

}  // namespace silo::calibration
