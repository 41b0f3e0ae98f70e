// Fitting TOMAS to outflow curves: recovery of known parameters from synthetic noisy curves,
// coverage of the standard errors, robust loss, gradients of the cost functions, degenerate data.
#include "silo/calibration/tomas_fit.hpp"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "silo/tomas/outflow_ode.hpp"
#include "silo/tomas/outflow_prediction.hpp"
#include "tomas_residuals.hpp"

namespace silo::calibration {
namespace {

using tomas::DragLaw;
using tomas::OutflowParameters;

OutflowCurveData Synthetic(const OutflowParameters& truth, double t_end, int points, double noise,
                           unsigned seed) {
  std::vector<double> times;
  for (int i = 0; i < points; ++i) times.push_back(t_end * (i + 1) / points);
  const auto curve = tomas::ComputeOutflowCurve(truth, times);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise);
  OutflowCurveData data;
  data.source = "synthetic";
  data.t = times;
  for (double v : curve.v) data.v.push_back(v + gauss(rng));
  return data;
}

OutflowParameters Truth() {
  OutflowParameters p;  // paper hopper, laminar drag
  p.t76 = 0.06;
  p.b_min = 0.003;
  return p;
}

TEST(TomasFit, RecoversKnownParametersWithinTwoStandardErrors) {
  const OutflowParameters truth = Truth();
  const OutflowCurveData data = Synthetic(truth, 0.5, 250, 0.005, 1);
  OutflowParameters base = truth;
  base.t76.reset();
  base.b_min = 0;
  const TomasFitResult fit = FitTomas(data, base);
  EXPECT_TRUE(fit.converged) << fit.ceres_summary;
  EXPECT_NEAR(fit.t76, 0.06, 2 * fit.t76_stderr);
  EXPECT_NEAR(fit.b_min, 0.003, 2 * fit.b_min_stderr);
  EXPECT_GT(fit.t76_stderr, 0);
  EXPECT_LT(fit.t76_stderr, 0.01 * 0.06);  // 250 points at 1 % noise pin t76 to well below 1 %
  EXPECT_NEAR(fit.rms, 0.005, 0.001);      // residuals are the noise
  EXPECT_GT(fit.r2, 0.99);
  EXPECT_NEAR(fit.noise_sigma, 0.005, 0.001);
  ASSERT_EQ(fit.correlation.size(), 2u);
  EXPECT_NEAR(fit.correlation[0][0], 1.0, 1e-12);
  EXPECT_LT(std::abs(fit.correlation[0][1]), 1.0);
  EXPECT_GT(fit.t76_predicted, 0);  // from geometry and drag, for comparison
}

TEST(TomasFit, StandardErrorsHaveNominalCoverage) {
  // Over 200 seeded replicates about 68 % of the estimates fall within one standard error. The
  // binomial standard deviation of the fraction is 0.033, so [0.58, 0.78] is a +-3 sigma band.
  const OutflowParameters truth = Truth();
  OutflowParameters base = truth;
  base.t76.reset();
  const int replicates = 200;
  int t76_in = 0, bmin_in = 0;
  for (int r = 0; r < replicates; ++r) {
    const OutflowCurveData data = Synthetic(truth, 0.4, 80, 0.01, 1000 + r);
    const TomasFitResult fit = FitTomas(data, base);
    t76_in += std::abs(fit.t76 - 0.06) <= fit.t76_stderr;
    bmin_in += std::abs(fit.b_min - 0.003) <= fit.b_min_stderr;
  }
  std::cout << "[ cover  ] within one standard error: t76 " << t76_in << "/" << replicates
            << ", b_min " << bmin_in << "/" << replicates << "\n";
  EXPECT_GE(t76_in, 0.58 * replicates);
  EXPECT_LE(t76_in, 0.78 * replicates);
  EXPECT_GE(bmin_in, 0.58 * replicates);
  EXPECT_LE(bmin_in, 0.78 * replicates);
}

TEST(TomasFit, GivenSigmaColumnIsUsedAsAbsoluteNoise) {
  const OutflowParameters truth = Truth();
  OutflowCurveData data = Synthetic(truth, 0.5, 200, 0.004, 7);
  data.sigma.assign(data.t.size(), 0.004);
  OutflowParameters base = truth;
  base.t76.reset();
  const TomasFitResult fit = FitTomas(data, base);
  EXPECT_FALSE(fit.noise_estimated);
  EXPECT_NEAR(fit.t76, 0.06, 2 * fit.t76_stderr);
}

TEST(TomasFit, RobustLossResistsAgglomerateBursts) {
  // Bursts: 5 % of the points get +0.3 m/s (a clump leaving the outlet). Least squares is pulled
  // up; Huber at 2 sigma stays within 3 standard errors of the truth.
  const OutflowParameters truth = Truth();
  OutflowCurveData data = Synthetic(truth, 0.5, 200, 0.005, 3);
  for (std::size_t i = 10; i < data.v.size(); i += 20) data.v[i] += 0.3;
  OutflowParameters base = truth;
  base.t76.reset();
  TomasFitOptions robust;
  robust.loss = RobustLoss::kHuber;
  const TomasFitResult plain = FitTomas(data, base);
  const TomasFitResult huber = FitTomas(data, base, robust);
  EXPECT_LT(std::abs(huber.b_min - 0.003), std::abs(plain.b_min - 0.003));
  EXPECT_NEAR(huber.b_min, 0.003, 3 * huber.b_min_stderr);
  EXPECT_NEAR(huber.t76, 0.06, 3 * huber.t76_stderr);
}

TEST(TomasFit, KaskasDragThroughCvodesSensitivities) {
  OutflowParameters truth = Truth();
  truth.drag = DragLaw::kKaskas;
  const OutflowCurveData data = Synthetic(truth, 0.5, 60, 0.005, 11);
  OutflowParameters base = truth;
  base.t76.reset();
  base.b_min = 0;
  const TomasFitResult fit = FitTomas(data, base);
  EXPECT_TRUE(fit.converged) << fit.ceres_summary;
  EXPECT_NEAR(fit.t76, 0.06, 2.5 * fit.t76_stderr);
  EXPECT_NEAR(fit.b_min, 0.003, 2.5 * fit.b_min_stderr);
}

TEST(TomasFit, FitsTheDragRateToo) {
  OutflowParameters truth = Truth();
  truth.drag_scale = 3.0;
  const OutflowCurveData data = Synthetic(truth, 0.6, 400, 0.002, 5);
  OutflowParameters base = truth;
  base.t76.reset();
  base.drag_scale = 1.0;
  TomasFitOptions options;
  options.fit_drag_scale = true;
  const TomasFitResult fit = FitTomas(data, base, options);
  ASSERT_EQ(fit.names.size(), 3u);
  EXPECT_NEAR(fit.drag_scale, 3.0, 2.5 * fit.drag_scale_stderr);
  EXPECT_NEAR(fit.drag_rate_K, 3.0 * tomas::BuildRateEquation(base).K,
              2.5 * fit.drag_scale_stderr * tomas::BuildRateEquation(base).K);
}

TEST(TomasFit, CostFunctionGradientsMatchNumericalDerivatives) {
  // Ceres' GradientChecker compares each Jacobian with central differences (relative precision
  // 1e-6 for the autodiff closed form; 1e-4 for the ODE, whose values carry the CVODES
  // tolerance 1e-9 into the difference quotient).
  detail::ModelConstants c;
  c.t76_scale = 0.05;
  c.unit_drag_K = 3.2;
  std::unique_ptr<ceres::CostFunction> closed(
      detail::ClosedFormResidual::Create(c, 0.07, 0.3, 0.01));
  double x_t76 = 1.2, x_bmin = 0.1, x_drag = 1.3;
  std::vector<double*> params = {&x_t76, &x_bmin, &x_drag};
  ceres::NumericDiffOptions nd;
  nd.ridders_relative_initial_step_size = 1e-3;  // Ridders widens this 32x: stay in b_min >= 0
  ceres::GradientChecker::ProbeResults results;
  const std::vector<const ceres::Manifold*>* kNoManifolds = nullptr;
  EXPECT_TRUE(
      ceres::GradientChecker(closed.get(), kNoManifolds, nd).Probe(params.data(), 1e-6, &results))
      << results.error_log;

  OutflowParameters base;
  base.drag = DragLaw::kKaskas;
  c.unit_drag_K = tomas::BuildRateEquation(base).K;
  auto cache =
      std::make_shared<detail::OdeCurveCache>(base, std::vector<double>{0.02, 0.07, 0.3}, c);
  for (std::size_t i = 0; i < 3; ++i) {
    detail::OdeResidual ode(cache, i, 0.3, 0.01);
    EXPECT_TRUE(ceres::GradientChecker(&ode, kNoManifolds, nd).Probe(params.data(), 1e-4, &results))
        << "point " << i << ": " << results.error_log;
  }
}

TEST(TomasFit, RefusesAFlatZeroCurve) {
  OutflowCurveData data;
  data.source = "arched.csv";
  std::mt19937_64 rng(9);
  std::normal_distribution<double> jitter(0.0, 1e-4);  // particles rattling in a stable arch
  for (int i = 0; i < 50; ++i) {
    data.t.push_back(0.01 * i);
    data.v.push_back(jitter(rng));
  }
  try {
    FitTomas(data, OutflowParameters{});
    FAIL() << "a flat zero curve was fitted";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("arched"), std::string::npos) << e.what();
  }
}

TEST(TomasFit, RefusesACurveThatNeverBecomesStationary) {
  const OutflowCurveData data = Synthetic(Truth(), 0.05, 100, 0.002, 2);  // t_end < t76
  OutflowParameters base = Truth();
  base.t76.reset();
  try {
    FitTomas(data, base);
    FAIL() << "a still-rising curve was fitted";
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("stationary"), std::string::npos) << e.what();
  }
}

TEST(TomasFit, RefusesTooFewPointsAndBadOptions) {
  OutflowCurveData data = Synthetic(Truth(), 0.5, 4, 0.001, 2);
  EXPECT_THROW(FitTomas(data, OutflowParameters{}), CalibrationError);
  TomasFitOptions none;
  none.fit_t76 = none.fit_b_min = none.fit_drag_scale = false;
  data = Synthetic(Truth(), 0.5, 50, 0.001, 2);
  EXPECT_THROW(FitTomas(data, OutflowParameters{}, none), InvalidParameters);
}

}  // namespace
}  // namespace silo::calibration
