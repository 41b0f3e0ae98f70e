// silo tomas: the TOMAS outflow model for one hopper (closed form, or CVODES for Kaskas drag).
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "commands.hpp"
#include "common_options.hpp"
#include "outflow_flags.hpp"
#include "silo/core/constants.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/tomas/outflow_prediction.hpp"

namespace silo::cli {
namespace {

using tomas::OutflowParameters;

struct TomasOptions {
  std::shared_ptr<OutflowFlags> model = std::make_shared<OutflowFlags>();
  double t_end = 0;  // 0: 10 t76
  int points = 201;
  std::string csv;
  std::string solver = "auto";
  bool json = false;
};

void Run(const TomasOptions& o) {
  const OutflowParameters params = BuildOutflowParameters(*o.model);
  const tomas::OutflowPrediction pred = tomas::Predict(params);
  const auto& eq = pred.equation;

  tomas::OutflowCurve curve;
  if (!o.csv.empty()) {
    const double t_end = o.t_end > 0 ? o.t_end : 10.0 * pred.t76.value_or(1.0);
    std::vector<double> times;
    for (int i = 0; i < o.points; ++i) times.push_back(t_end * i / (o.points - 1));
    if (o.solver == "cvodes" && pred.closed_form) {
      tomas::OdeSolution sol = tomas::OutflowOde(params).Solve(times);
      curve.t = times;
      curve.v = sol.v;
      curve.h = sol.h;
      curve.method = "cvodes";
      curve.statistics = sol.statistics;
      for (double v : curve.v) curve.mass_flow.push_back(pred.bulk_density * pred.outlet_area * v);
    } else {
      curve = tomas::ComputeOutflowCurve(params, times);
    }
    CsvWriter csv({"t", "v", "v_over_v_st", "h", "mass_flow"});
    for (std::size_t i = 0; i < curve.t.size(); ++i)
      csv.AddRow({curve.t[i], curve.v[i], pred.v_st > 0 ? curve.v[i] / pred.v_st : 0.0, curve.h[i],
                  curve.mass_flow[i]});
    csv.Write(o.csv);
  }

  if (o.json) {
    nlohmann::json j = {{"discharges", pred.discharges},
                        {"verdict", pred.verdict},
                        {"t76", pred.t76 ? nlohmann::json(*pred.t76) : nlohmann::json(nullptr)},
                        {"v_st", pred.v_st},
                        {"v_st_drag_free", pred.v_st_drag_free},
                        {"b_min_over_b", pred.b_min_over_b},
                        {"mass_flow", pred.mass_flow_st},
                        {"drag_rate_K", eq.K},
                        {"driving_acceleration_A", eq.A},
                        {"convective_C", eq.C_geometric},
                        {"quadratic_Q", eq.Q},
                        {"bulk_density", pred.bulk_density},
                        {"outlet_area", pred.outlet_area},
                        {"closed_form", pred.closed_form},
                        {"parameters", OutflowParametersJson(params)}};
    if (!o.csv.empty()) {
      j["csv"] = o.csv;
      j["curve_method"] = curve.method;
      j["cvodes_steps"] = curve.statistics.steps;
    }
    PrintJson(j);
    return;
  }
  std::cout << fmt::format(
      "TOMAS outflow, {} hopper, b = {:.4g} m, half-angle {:.3g} deg, drag {}\n",
      tomas::ToString(params.shape), params.outlet_width, RadToDeg(params.hopper_half_angle),
      tomas::ToString(params.drag));
  std::cout << fmt::format("  verdict                 {}\n", pred.verdict);
  std::cout << fmt::format("  b_min/b                 {:.4g}\n", pred.b_min_over_b);
  if (pred.discharges) {
    std::cout << fmt::format("  v_st                    {:.4g} m/s  (drag-free {:.4g} m/s)\n",
                             pred.v_st, pred.v_st_drag_free);
    std::cout << fmt::format("  t76                     {:.4g} s\n", *pred.t76);
    std::cout << fmt::format(
        "  mass flow (stationary)  {:.4g} kg/s{}\n", pred.mass_flow_st,
        params.shape == tomas::HopperShape::kWedge ? " (per slot_length)" : "");
  }
  std::cout << fmt::format("  A = {:.5g} m/s^2, K = {:.5g} 1/s, C = {:.5g} 1/m, Q = {:.5g} 1/m\n",
                           eq.A, eq.K, eq.C_geometric, eq.Q);
  if (!o.csv.empty())
    std::cout << fmt::format("  wrote {} ({} points, {})\n", o.csv, curve.t.size(), curve.method);
}

}  // namespace

void RegisterTomasCommand(CLI::App& app) {
  auto opts = std::make_shared<TomasOptions>();
  CLI::App* cmd = app.add_subcommand(
      "tomas",
      "TOMAS non-stationary hopper outflow (paper Eq. 1): v_st, t76, b_min/b, mass flow, v(t).\n"
      "Parameters come from FILE.toml (keys named like the flags, with underscores) and are\n"
      "overridden by flags. SI units; air and g = 9.81 by default. The drag term uses\n"
      "K = 9 eta/(rho_s d^2 eps^2): the paper prints 'g' for '9', which is not a rate.");
  cmd->add_option("file", opts->model->file, "parameter file (TOML)")->check(CLI::ExistingFile);
  AddOutflowFlags(cmd, opts->model, /*with_t76=*/true);
  cmd->add_option("--t-end", opts->t_end, "end time of the CSV curve [s] (default 10 t76)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--points", opts->points, "number of points of the CSV curve (default 201)")
      ->check(CLI::Range(2, 10000000));
  cmd->add_option("--csv", opts->csv,
                  "write v(t) to this CSV file (columns t [s], v [m/s], "
                  "v_over_v_st [-], h [m], mass_flow [kg/s])");
  cmd->add_option("--solver", opts->solver,
                  "curve solver: auto (closed form where it exists), cvodes (always the ODE)")
      ->check(CLI::IsMember({"auto", "cvodes"}));
  AddJsonFlag(*cmd, opts->json, "print the results as a JSON object");
  SetRun(*cmd, opts, Run);
}

}  // namespace silo::cli
