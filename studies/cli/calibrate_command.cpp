// silo calibrate tomas: fit t76 and b_min (optionally the drag) of the TOMAS model to a curve.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "common_options.hpp"
#include "outflow_flags.hpp"
#include "scene_parameters.hpp"
#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"

namespace silo::cli {
namespace {

struct CalibrateTomasOptions {
  std::string curve;
  std::shared_ptr<OutflowFlags> model = std::make_shared<OutflowFlags>();
  std::string fit = "t76,b_min";
  calibration::CurveColumns columns;
  std::string sigma_column;
  std::string loss = "none";
  double loss_scale = 2.0;
  std::optional<double> b_min_jenike, b_min_reduction;
  std::string csv;
  std::string scene;  // hopper scene: fixed parameters from it (needs the DEM modules)
  bool json = false;
};

calibration::TomasFitOptions ParseFitList(const CalibrateTomasOptions& o) {
  calibration::TomasFitOptions f;
  f.fit_t76 = f.fit_b_min = f.fit_drag_scale = false;
  std::stringstream list(o.fit);
  std::string name;
  while (std::getline(list, name, ',')) {
    if (name == "t76")
      f.fit_t76 = true;
    else if (name == "b_min")
      f.fit_b_min = true;
    else if (name == "drag_scale" || name == "K")
      f.fit_drag_scale = true;
    else
      throw InputError(InputLocation{}, "--fit", name,
                       "unknown parameter; choose from t76, b_min, drag_scale (alias K)");
  }
  f.loss = *calibration::ParseRobustLoss(o.loss);
  f.loss_scale = o.loss_scale;
  return f;
}

void Run(const CalibrateTomasOptions& o) {
  tomas::OutflowParameters scene_base;
  if (!o.scene.empty()) {
    if (!o.model->file.empty())
      throw InputError(InputLocation{}, "--scene", o.scene,
                       "give --scene or --parameters, not both");
    scene_base = TomasParametersOfScene(o.scene);
  }
  tomas::OutflowParameters base = BuildOutflowParameters(*o.model, scene_base);
  calibration::CurveColumns columns = o.columns;
  if (!o.sigma_column.empty()) columns.sigma_column = o.sigma_column;
  const calibration::TomasFitOptions fit_options = ParseFitList(o);
  if (fit_options.fit_b_min) base.b_min = 0.0;  // start from an open outlet
  const calibration::OutflowCurveData data = calibration::ReadOutflowCurve(o.curve, columns);
  const calibration::TomasFitResult r = calibration::FitTomas(data, base, fit_options);

  if (!o.csv.empty()) {
    CsvWriter csv({"t", "v", "v_fit", "residual"});
    for (std::size_t i = 0; i < r.t.size(); ++i)
      csv.AddRow({r.t[i], r.v[i], r.v_fit[i], r.v[i] - r.v_fit[i]});
    csv.Write(o.csv);
  }
  const double b = base.outlet_width;
  if (o.json) {
    nlohmann::json j = {{"t76", r.t76},
                        {"t76_stderr", r.t76_stderr},
                        {"b_min", r.b_min},
                        {"b_min_stderr", r.b_min_stderr},
                        {"b_min_over_b", r.b_min / b},
                        {"drag_scale", r.drag_scale},
                        {"drag_scale_stderr", r.drag_scale_stderr},
                        {"drag_rate_K", r.drag_rate_K},
                        {"v_st", r.v_st},
                        {"rms", r.rms},
                        {"r2", r.r2},
                        {"t76_predicted", r.t76_predicted},
                        {"fitted", r.names},
                        {"correlation", r.correlation},
                        {"noise_sigma", r.noise_sigma},
                        {"noise_estimated", r.noise_estimated},
                        {"points", r.points},
                        {"iterations", r.iterations},
                        {"converged", r.converged},
                        {"loss", o.loss},
                        {"ceres_summary", r.ceres_summary},
                        {"curve", o.curve},
                        {"parameters", OutflowParametersJson(base)}};
    nlohmann::json others = nlohmann::json::object();
    if (o.b_min_jenike) others["jenike"] = *o.b_min_jenike;
    if (o.b_min_reduction) others["outlet_reduction"] = *o.b_min_reduction;
    j["b_min_other_sources"] = others;
    if (!o.csv.empty()) j["csv"] = o.csv;
    PrintJson(j);
    return;
  }
  std::cout << fmt::format("TOMAS fit of {} ({} points, loss {}, noise {:.3g} m/s {})\n", o.curve,
                           r.points, o.loss, r.noise_sigma,
                           r.noise_estimated ? "estimated" : "from the sigma column");
  std::cout << fmt::format(
      "  t76        {:.5g} +- {:.2g} s   (predicted from geometry and drag: {:.5g} s)\n", r.t76,
      r.t76_stderr, r.t76_predicted);
  std::cout << fmt::format("  b_min      {:.5g} +- {:.2g} m   b_min/b = {:.4g}\n", r.b_min,
                           r.b_min_stderr, r.b_min / b);
  if (fit_options.fit_drag_scale)
    std::cout << fmt::format("  drag_scale {:.5g} +- {:.2g}   K = {:.5g} 1/s\n", r.drag_scale,
                             r.drag_scale_stderr, r.drag_rate_K);
  if (o.b_min_jenike)
    std::cout << fmt::format("  b_min (Jenike)           {:.5g} m\n", *o.b_min_jenike);
  if (o.b_min_reduction)
    std::cout << fmt::format("  b_min (outlet reduction) {:.5g} m\n", *o.b_min_reduction);
  std::cout << fmt::format("  v_st {:.4g} m/s, rms {:.3g} m/s, R^2 {:.5f}\n", r.v_st, r.rms, r.r2);
  for (std::size_t a = 0; a < r.names.size(); ++a)
    for (std::size_t c = a + 1; c < r.names.size(); ++c)
      std::cout << fmt::format("  corr({}, {}) = {:.3f}\n", r.names[a], r.names[c],
                               r.correlation[a][c]);
  std::cout << "  ceres: " << r.ceres_summary << "\n";
  if (!o.csv.empty()) std::cout << "  wrote " << o.csv << "\n";
}

}  // namespace

void RegisterCalibrateCommand(CLI::App& app) {
  CLI::App* calibrate =
      app.add_subcommand("calibrate", "Ceres calibration of models against curves");
  calibrate->require_subcommand(1);
  auto o = std::make_shared<CalibrateTomasOptions>();
  CLI::App* cmd = calibrate->add_subcommand(
      "tomas",
      "Fit t76 and b_min (b fixed; optionally the drag via drag_scale) of the TOMAS model (paper\n"
      "Eq. 1) to an outflow curve v(t), e.g. a DEM run's timeseries.csv. Reports values, standard\n"
      "errors and correlations from Ceres' covariance, rms, R^2, and t76 predicted from geometry.");
  cmd->add_option("curve", o->curve,
                  "CSV with a time column [s or ms] and a velocity column "
                  "[m/s or mm/s] (unit row optional; SI if absent)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--parameters", o->model->file,
                  "TOMAS parameter file (TOML, as for silo tomas) with the fixed hopper, particle "
                  "and fluid parameters")
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--scene", o->scene,
         "hopper scene (TOML, as for silo dem run): b, half-angle, particles and air from it; "
         "the flags below override (e.g. --porosity, default 0.40)")
      ->check(CLI::ExistingFile);
  AddOutflowFlags(cmd, o->model, /*with_t76=*/false);
  cmd->add_option("--fit", o->fit,
                  "comma-separated parameters to fit: t76, b_min, drag_scale "
                  "(default t76,b_min)");
  cmd->add_option("--time-column", o->columns.time_column, "name of the time column (default t)");
  cmd->add_option("--velocity-column", o->columns.velocity_column,
                  "name of the velocity column (default v_outlet)");
  cmd->add_option("--sigma-column", o->sigma_column,
                  "column with the standard deviation of each velocity [m/s]; default: the noise "
                  "is estimated from the curve");
  cmd->add_option("--t-min", o->columns.t_min, "start of the fit window [s] (default 0)");
  cmd->add_option("--t-max", o->columns.t_max, "end of the fit window [s] (default: end of data)");
  cmd->add_option("--loss", o->loss, "robust loss: none (default), huber, cauchy, soft_l1")
      ->check(CLI::IsMember({"none", "huber", "cauchy", "soft_l1"}));
  cmd->add_option("--loss-scale", o->loss_scale,
                  "robust loss scale in units of the noise sigma [-] (default 2)")
      ->check(CLI::PositiveNumber);
  cmd->add_option_function<double>(
      "--b-min-jenike", [o](const double& v) { o->b_min_jenike = v; },
      "b_min from Jenike's method [m], reported side by side");
  cmd->add_option_function<double>(
      "--b-min-reduction", [o](const double& v) { o->b_min_reduction = v; },
      "b_min from an outlet-reduction study [m], reported side by side");
  cmd->add_option("--csv", o->csv,
                  "write the data and fitted curve: columns t [s], v, v_fit, "
                  "residual [m/s]");
  AddJsonFlag(*cmd, o->json, "print the results as a JSON object");
  SetRun(*cmd, o, Run);
}

}  // namespace silo::cli
