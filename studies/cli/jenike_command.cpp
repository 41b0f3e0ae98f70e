// silo jenike: Jenike's minimum outlet b_min from shear-test data or from evaluated values
// (tomas/ Jenike chain, issue 3; docs/jenike.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.hpp"
#include "common_options.hpp"
#include "silo/core/constants.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/tomas/critical_outlet.hpp"
#include "silo/tomas/enstad_flow_factor.hpp"
#include "silo/tomas/flow_factor.hpp"
#include "silo/tomas/flowability.hpp"
#include "silo/tomas/shear_test.hpp"
#include "silo/tomas/shear_test_evaluation.hpp"
#include "silo/tomas/shear_test_material.hpp"

namespace silo::cli {
namespace {

namespace jk = tomas::jenike;
using nlohmann::json;

struct JenikeOptions {
  std::string sheartest;
  std::string shape = "cone";
  std::optional<double> half_angle, phi_e, phi_x, bulk_density, flow_factor;
  std::string flow_function_file, unit;
  std::string flow_function_model = "auto";
  std::string arch_factor = "jenike";
  double gravity = kStandardGravity;
  std::string out_dir, ff_table;
  bool json = false;
};

const InputLocation kCommandLine{};

[[noreturn]] void FlagError(const std::string& flag, double value, const std::string& rule) {
  throw InputError(kCommandLine, flag, fmt::format("{:g}", value), rule);
}

void ValidateFlags(const JenikeOptions& o) {
  auto in_open = [](std::optional<double> v, double lo, double hi) {
    return !v || (std::isfinite(*v) && *v > lo && *v < hi);
  };
  if (!in_open(o.half_angle, 0, 90))
    FlagError("--half-angle", *o.half_angle, "must be in (0, 90) deg");
  if (!in_open(o.phi_e, 0, 90)) FlagError("--phi-e", *o.phi_e, "must be in (0, 90) deg");
  if (o.phi_x && !(std::isfinite(*o.phi_x) && *o.phi_x >= 0 && *o.phi_x < 90))
    FlagError("--phi-x", *o.phi_x, "must be in [0, 90) deg");
  if (!in_open(o.bulk_density, 0, 1e5))
    FlagError("--bulk-density", *o.bulk_density, "must be in (0, 1e5) kg/m^3");
  if (!in_open(o.flow_factor, 0, 1e3))
    FlagError("--flow-factor", *o.flow_factor, "must be in (0, 1000)");
  if (!(std::isfinite(o.gravity) && o.gravity > 0))
    FlagError("--gravity", o.gravity, "must be > 0 m/s^2");
}

// Flow function given directly: CSV with columns sigma_1, sigma_c and a unit row or --unit.
std::vector<jk::FlowFunctionPoint> ReadFlowFunctionCsv(const std::string& path,
                                                       const std::string& unit_flag) {
  const CsvTable csv = CsvTable::Read(path);
  const auto s1 = csv.ColumnValues("sigma_1", path), sc = csv.ColumnValues("sigma_c", path);
  const InputLocation where{path, 0};
  double factor = 0;
  if (!csv.units.empty()) {
    const auto u1 = csv.units[csv.Column("sigma_1", path)],
               uc = csv.units[csv.Column("sigma_c", path)];
    if (u1 != uc)
      throw InputError(where, "unit row", u1 + "," + uc, "sigma_1 and sigma_c must share one unit");
    if (!unit_flag.empty() && unit_flag != u1)
      throw InputError(kCommandLine, "--unit", unit_flag,
                       "contradicts the unit row of " + path + " (" + u1 + ")");
    factor = jk::StressUnitToPascal(u1, where, "unit row");
  } else if (!unit_flag.empty()) {
    factor = jk::StressUnitToPascal(unit_flag, kCommandLine, "--unit");
  } else {
    throw InputError(where, "unit row", "(missing)",
                     "give a unit row (Pa or kPa) under the header or --unit Pa|kPa");
  }
  std::vector<jk::FlowFunctionPoint> points;
  for (std::size_t i = 0; i < s1.size(); ++i) {
    if (!(s1[i] > 0))
      throw InputError(where, fmt::format("row {} sigma_1", i + 1), fmt::format("{:g}", s1[i]),
                       "must be > 0");
    if (!(sc[i] >= 0))
      throw InputError(where, fmt::format("row {} sigma_c", i + 1), fmt::format("{:g}", sc[i]),
                       "must be >= 0");
    points.push_back({s1[i] * factor, sc[i] * factor});
  }
  if (points.size() < 2)
    throw InputError(where, "rows", std::to_string(points.size()),
                     "a flow function needs at least 2 rows");
  return points;
}

json Optional(const std::optional<double>& v, double scale = 1.0) {
  return v ? json(*v * scale) : json(nullptr);
}

// A level's class on Jenike's scale of ffc (tomas/flowability.hpp: the one rule for every output).
const char* LevelFlowability(const jk::LevelEvaluation& l) {
  return jk::FlowabilityName(jk::ClassifyFlowability(l.circles.sigma_1, l.circles.sigma_c));
}

void WriteFlowFactorTable(const std::string& path) {
  CsvWriter csv({"m", "phi_e_deg", "phi_x_deg", "half_angle_deg", "flow_factor"});
  for (const auto& row : jk::ComputeFlowFactorTable())
    csv.AddRow({row.shape == tomas::HopperShape::kCone ? 1.0 : 0.0, RadToDeg(row.phi_e),
                RadToDeg(row.phi_x), RadToDeg(row.half_angle), row.flow_factor.value_or(0.0)});
  csv.Write(path);
}

// Angles only (no shear test, no flow function): the flow factor and the mass-flow limit need only
// phi_e, phi_x and the half-angle (issue 15); b_min needs a flow function and is reported as such.
void RunAnglesOnly(const JenikeOptions& o, tomas::HopperShape shape, double theta) {
  const double phi_e = DegToRad(*o.phi_e), phi_x = DegToRad(*o.phi_x);
  std::optional<double> ff = o.flow_factor;
  if (!ff)
    if (const auto computed = jk::ComputeFlowFactor(shape, phi_e, phi_x, theta))
      ff = computed->flow_factor;
  const jk::MassFlowLimitResult limit = jk::MassFlowLimit(shape, phi_e, phi_x);
  const std::optional<double> closed =
      shape == tomas::HopperShape::kCone ? jk::MassFlowLimitClosedForm(phi_e, phi_x) : std::nullopt;
  const bool mass_flow =
      ff.has_value() && (o.flow_factor || theta <= limit.half_angle || !limit.bounded);
  // Plain double + flag: an optional here trips GCC 12's -Wmaybe-uninitialized through json's
  // inlining.
  const double enstad = mass_flow ? jk::EnstadFlowFactor(shape, phi_e, phi_x, theta) : 0.0;
  const std::string verdict =
      mass_flow ? "needs flow function" : jk::VerdictName(jk::Verdict::kFunnelFlow);
  const std::string explanation = mass_flow ? "ff and the mass-flow limit need only the angles; "
                                              "b_min needs a flow function (a shear test "
                                              "with >= 2 consolidation levels, or --flow-function)"
                                            : fmt::format(
                                                  "no mass-flow stress field at half-angle {:.3f} "
                                                  "deg (limit {:.3f} deg): funnel flow",
                                                  *o.half_angle, RadToDeg(limit.half_angle));
  if (o.json) {
    const json j = {{"shape", o.shape},
                    {"half_angle_deg", *o.half_angle},
                    {"verdict", verdict},
                    {"explanation", explanation},
                    {"flow_factor", mass_flow ? Optional(ff) : json(nullptr)},
                    {"flow_factor_source", o.flow_factor ? "given" : "radial stress field"},
                    {"enstad_flow_factor", mass_flow ? json(enstad) : json(nullptr)},
                    {"mass_flow_limit_deg", RadToDeg(limit.half_angle)},
                    {"mass_flow_limit_bounded", limit.bounded},
                    {"mass_flow_limit_closed_form_deg", Optional(closed, 180 / kPi)},
                    {"phi_e_deg", *o.phi_e},
                    {"phi_x_deg", *o.phi_x},
                    {"sigma_1_crit", nullptr},
                    {"sigma_c_crit", nullptr},
                    {"b_min", nullptr}};
    cli::PrintJson(j);
    return;
  }
  std::cout << fmt::format(
      "Jenike flow factor: {} hopper, half-angle {:g} deg, phi_e {:g} deg, phi_x {:g} deg\n",
      o.shape, *o.half_angle, *o.phi_e, *o.phi_x);
  if (mass_flow)
    std::cout << fmt::format("  flow factor ff          {:.4f} ({})\n", *ff,
                             o.flow_factor ? "given" : "radial stress field");
  if (mass_flow) std::cout << fmt::format("  Enstad ff (cross-check) {:.4f}\n", enstad);
  std::cout << fmt::format("  mass-flow limit         {}\n",
                           limit.bounded ? fmt::format("{:.3f} deg", RadToDeg(limit.half_angle))
                                         : std::string("none below 89 deg"));
  std::cout << fmt::format("  verdict                 {}: {}\n", verdict, explanation);
}

// The material model of the Jenike chain: the shear test's (tomas/shear_test_material.hpp) or a
// flow-function CSV, then the flags override it; the rules of what must be given.
struct JenikeInputs {
  std::optional<jk::ShearTest> test;
  std::optional<jk::ShearTestEvaluation> ev;
  jk::MaterialModel material;
  jk::FlowFunctionFits fits;
};

JenikeInputs ReadMaterial(const JenikeOptions& o) {
  JenikeInputs in;
  jk::ShearTestEvaluationOptions eo;
  eo.flow_function = jk::ParseFlowFunctionChoice(o.flow_function_model);
  if (!o.sheartest.empty()) {
    in.test = jk::ReadShearTestFile(o.sheartest);
    in.ev = jk::EvaluateShearTest(*in.test, eo);
  }
  jk::MaterialModel& material = in.material;
  const std::optional<jk::ShearTestEvaluation>& ev = in.ev;
  if (!o.flow_function_file.empty()) {
    in.fits =
        jk::FitFlowFunction(ReadFlowFunctionCsv(o.flow_function_file, o.unit), eo.flow_function);
    material.flow_function = in.fits.chosen;
    material.sigma_1_min = in.fits.sigma_1_min;
    material.sigma_1_max = in.fits.sigma_1_max;
    if (ev) {
      material.phi_e = ev->phi_e;
      if (ev->wall) material.phi_x = ev->wall->phi_x;
      if (ev->bulk_density) material.bulk_density = *ev->bulk_density;
    }
  } else if (ev) {
    if (!ev->flow_function)
      throw InputError(
          InputLocation{o.sheartest, 0}, "level", std::to_string(ev->levels.size()),
          "a flow function needs at least 2 consolidation levels (or give --flow-function)");
    material = jk::MaterialFromShearTest(*ev, o.sheartest);
    in.fits = *ev->flow_function;
  } else {
    throw InputError(kCommandLine, "SHEARTEST / --flow-function", "",
                     "give a shear-test file or a flow-function CSV");
  }
  if (o.phi_e) material.phi_e = jk::StressCurve::Constant(DegToRad(*o.phi_e));
  if (o.phi_x) material.phi_x = jk::StressCurve::Constant(DegToRad(*o.phi_x));
  if (o.bulk_density) material.bulk_density = jk::StressCurve::Constant(*o.bulk_density);
  if (material.bulk_density.empty())
    throw InputError(kCommandLine, "--bulk-density", "",
                     "is required: no bulk_density for every level in the shear test");
  if (!o.flow_factor && material.phi_e.empty())
    throw InputError(kCommandLine, "--phi-e", "",
                     "is required (or a shear-test file, or --flow-factor)");
  if (!o.flow_factor && material.phi_x.empty())
    throw InputError(kCommandLine, "--phi-x", "",
                     "is required (or wall points in the shear-test file, or --flow-factor)");
  if (material.phi_e.empty() != material.phi_x.empty())
    throw InputError(kCommandLine, material.phi_e.empty() ? "--phi-e" : "--phi-x", "",
                     "give phi_e and phi_x together (the mass-flow limit needs both)");

  return in;
}

// flow_function.csv, ff_line.csv and (with a shear test) levels.csv in --out, for plotting.
std::vector<std::string> WriteCsvOutputs(const JenikeOptions& o, const JenikeInputs& in,
                                         const jk::CriticalOutletResult& r) {
  const jk::FlowFunctionFits* fits = &in.fits;
  const std::optional<jk::ShearTestEvaluation>& ev = in.ev;
  const std::optional<jk::ShearTest>& test = in.test;
  // CSV outputs for plotting.
  std::vector<std::string> written;
  if (!o.out_dir.empty()) {
    const std::filesystem::path dir(o.out_dir);
    const double top = std::max(fits->sigma_1_max, r.sigma_1_crit.value_or(0.0)) * 1.5;
    CsvWriter ffun(
        fits->power_law
            ? std::vector<std::string>{"sigma_1", "sigma_c", "sigma_c_linear", "sigma_c_power_law"}
            : std::vector<std::string>{"sigma_1", "sigma_c", "sigma_c_linear"});
    CsvWriter ffline({"sigma_1", "sigma_1_over_ff"});
    for (int i = 0; i <= 200; ++i) {
      const double s = top * i / 200;
      std::vector<double> row{s, fits->chosen(s), fits->linear(s)};
      if (fits->power_law) row.push_back((*fits->power_law)(s));
      ffun.AddRow(row);
      if (r.flow_factor) ffline.AddRow({s, s / *r.flow_factor});
    }
    ffun.Write((dir / "flow_function.csv").string());
    written.push_back((dir / "flow_function.csv").string());
    if (r.flow_factor) {
      ffline.Write((dir / "ff_line.csv").string());
      written.push_back((dir / "ff_line.csv").string());
    }
    if (ev) {
      CsvWriter lv({"level", "sigma_pre", "tau_pre", "phi_lin_deg", "tau_c", "rms_residual",
                    "sigma_1", "sigma_2", "sigma_c", "phi_e_deg", "ffc", "bulk_density"});
      for (std::size_t i = 0; i < ev->levels.size(); ++i) {
        const auto& l = ev->levels[i];
        const auto& c = l.circles;
        lv.AddRow({static_cast<double>(i + 1), test->levels[i].pre_shear.sigma,
                   test->levels[i].pre_shear.tau, RadToDeg(c.phi_lin), c.tau_c,
                   l.locus.rms_residual, c.sigma_1, c.sigma_2, c.sigma_c, RadToDeg(c.phi_e), l.ffc,
                   l.bulk_density.value_or(0.0)});
      }
      lv.Write((dir / "levels.csv").string());
      written.push_back((dir / "levels.csv").string());
    }
  }

  return written;
}

void PrintJenikeJson(const JenikeOptions& o, const JenikeInputs& in,
                     const jk::CriticalOutletResult& r, const jk::CriticalOutletOptions& co,
                     tomas::HopperShape shape, const std::vector<std::string>& written) {
  const jk::FlowFunctionFits* fits = &in.fits;
  const std::optional<jk::ShearTestEvaluation>& ev = in.ev;
  const std::optional<jk::ShearTest>& test = in.test;
  const std::string h_formula = jk::ArchFactorFormula(co.arch_factor, shape);
  json levels = json::array();
  if (ev) {
    for (std::size_t i = 0; i < ev->levels.size(); ++i) {
      const auto& l = ev->levels[i];
      const auto& c = l.circles;
      json lj = {{"sigma_pre", test->levels[i].pre_shear.sigma},
                 {"tau_pre", test->levels[i].pre_shear.tau},
                 {"phi_lin_deg", RadToDeg(c.phi_lin)},
                 {"tau_c", c.tau_c},
                 {"residuals", l.locus.residuals},
                 {"rms_residual", l.locus.rms_residual},
                 {"sigma_1", c.sigma_1},
                 {"sigma_2", c.sigma_2},
                 {"sigma_c", c.sigma_c},
                 {"phi_e_deg", RadToDeg(c.phi_e)},
                 {"ffc", l.ffc},
                 {"flowability", LevelFlowability(l)},
                 {"cohesion_clamped", c.cohesion_clamped},
                 {"bulk_density", Optional(l.bulk_density)}};
      if (l.warren_spring)
        lj["warren_spring"] = {{"C", l.warren_spring->cohesion},
                               {"T", l.warren_spring->tensile},
                               {"n", l.warren_spring->exponent},
                               {"rms_residual", l.warren_spring->rms_residual}};
      levels.push_back(lj);
    }
  }
  json ffj = {{"model", jk::FlowFunctionModelName(fits->chosen.model)},
              {"formula", fits->chosen.Describe()},
              {"reason", fits->reason},
              {"linear",
               {{"intercept", fits->linear.intercept},
                {"slope", fits->linear.slope},
                {"rms_residual", fits->linear.rms_residual}}},
              {"sigma_1_min", fits->sigma_1_min},
              {"sigma_1_max", fits->sigma_1_max}};
  if (fits->power_law)
    ffj["power_law"] = {{"coefficient", fits->power_law->coefficient},
                        {"exponent", fits->power_law->exponent},
                        {"rms_residual", fits->power_law->rms_residual}};
  json j = {{"shape", o.shape},
            {"half_angle_deg", *o.half_angle},
            {"verdict", jk::VerdictName(r.verdict)},
            {"explanation", r.explanation},
            {"flow_factor", Optional(r.flow_factor)},
            {"flow_factor_source", r.flow_factor_given ? "given" : "radial stress field"},
            {"enstad_flow_factor", Optional(r.enstad_flow_factor)},
            {"mass_flow_limit_deg", Optional(r.mass_flow_limit, 180 / kPi)},
            {"mass_flow_limit_bounded", r.mass_flow_limit_bounded},
            {"mass_flow_limit_closed_form_deg", Optional(r.mass_flow_limit_closed_form, 180 / kPi)},
            {"sigma_1_crit", Optional(r.sigma_1_crit)},
            {"sigma_c_crit", Optional(r.sigma_c_crit)},
            {"phi_e_deg", Optional(r.phi_e, 180 / kPi)},
            {"phi_x_deg", Optional(r.phi_x, 180 / kPi)},
            {"bulk_density", r.bulk_density > 0 ? json(r.bulk_density) : json(nullptr)},
            {"arch_factor", Optional(r.arch_factor)},
            {"arch_factor_choice", jk::ArchFactorName(co.arch_factor)},
            {"arch_factor_formula", h_formula},
            {"b_min", Optional(r.b_min)},
            {"iterations", r.iterations},
            {"extrapolated", r.extrapolated},
            {"flow_function", ffj},
            {"levels", levels},
            {"files", written}};
  cli::PrintJson(j);
}

void PrintTable(const JenikeOptions& o, const JenikeInputs& in, const jk::CriticalOutletResult& r,
                const jk::CriticalOutletOptions& co, tomas::HopperShape shape,
                const std::vector<std::string>& written) {
  const jk::FlowFunctionFits* fits = &in.fits;
  const std::optional<jk::ShearTestEvaluation>& ev = in.ev;
  const std::optional<jk::ShearTest>& test = in.test;
  const std::string h_formula = jk::ArchFactorFormula(co.arch_factor, shape);

  std::cout << fmt::format("Jenike minimum outlet: {} hopper, half-angle {:g} deg\n", o.shape,
                           *o.half_angle);
  if (ev) {
    std::cout << fmt::format("Shear test {}{} ({} levels), stresses in kPa\n", o.sheartest,
                             test->name.empty() ? "" : " \"" + test->name + "\"",
                             ev->levels.size());
    std::cout << " lvl  sig_pre  tau_pre  phi_lin   tau_c  rms_res  sigma_1  sigma_2  sigma_c   "
                 "phi_e    ffc   rho_b  WS n  flowability\n";
    for (std::size_t i = 0; i < ev->levels.size(); ++i) {
      const auto& l = ev->levels[i];
      const auto& c = l.circles;
      std::cout << fmt::format(
          "{:4d} {:8.4g} {:8.4g} {:8.3f} {:7.4g} {:8.2g} {:8.4g} {:8.4g} {:8.4g} {:7.3f} {:6.3g} "
          "{:7.5g} {:>5} {}\n",
          i + 1, test->levels[i].pre_shear.sigma / 1e3, test->levels[i].pre_shear.tau / 1e3,
          RadToDeg(c.phi_lin), c.tau_c / 1e3, l.locus.rms_residual / 1e3, c.sigma_1 / 1e3,
          c.sigma_2 / 1e3, c.sigma_c / 1e3, RadToDeg(c.phi_e), l.ffc, l.bulk_density.value_or(0.0),
          l.warren_spring ? fmt::format("{:.3f}", l.warren_spring->exponent) : "-",
          LevelFlowability(l));
    }
  }
  std::cout << fmt::format("  flow function           {} ({})\n", fits->chosen.Describe(),
                           fits->reason);
  if (r.phi_e)
    std::cout << fmt::format("  phi_e, phi_x            {:.3f} deg, {:.3f} deg\n",
                             RadToDeg(*r.phi_e), RadToDeg(*r.phi_x));
  if (r.flow_factor)
    std::cout << fmt::format("  flow factor ff          {:.4f} ({})\n", *r.flow_factor,
                             r.flow_factor_given ? "given" : "radial stress field");
  if (r.enstad_flow_factor)
    std::cout << fmt::format("  Enstad ff (cross-check) {:.4f}\n", *r.enstad_flow_factor);
  if (r.mass_flow_limit)
    std::cout << fmt::format(
        "  mass-flow limit         {}{}\n",
        r.mass_flow_limit_bounded ? fmt::format("{:.3f} deg", RadToDeg(*r.mass_flow_limit))
                                  : std::string("none below 89 deg"),
        r.mass_flow_limit_closed_form
            ? fmt::format(" (closed form {:.3f} deg)", RadToDeg(*r.mass_flow_limit_closed_form))
            : std::string());
  else
    std::cout << "  mass-flow limit         not checked (phi_e, phi_x not given)\n";
  if (r.sigma_1_crit)
    std::cout << fmt::format(
        "  sigma_1,crit            {:.5g} Pa\n  sigma_c,crit            {:.5g} Pa\n",
        *r.sigma_1_crit, *r.sigma_c_crit);
  if (r.arch_factor)
    std::cout << fmt::format("  H                       {:.4f}  {}\n", *r.arch_factor, h_formula);
  if (r.b_min)
    std::cout << fmt::format("  b_min                   {:.4g} m  (rho_b = {:.5g} kg/m^3)\n",
                             *r.b_min, r.bulk_density);
  std::cout << fmt::format("  verdict                 {}: {}\n", jk::VerdictName(r.verdict),
                           r.explanation);
  for (const auto& f : written) std::cout << "  wrote " << f << "\n";
}

void Run(const JenikeOptions& o) {
  ValidateFlags(o);
  if (!o.ff_table.empty()) {
    WriteFlowFactorTable(o.ff_table);
    if (!o.half_angle) {
      std::cout << "wrote " << o.ff_table << "\n";
      return;
    }
  }
  if (!o.half_angle)
    throw InputError(kCommandLine, "--half-angle", "",
                     "is required (hopper half-angle from the vertical [deg])");
  const auto shape = o.shape == "wedge" ? tomas::HopperShape::kWedge : tomas::HopperShape::kCone;
  const double theta = DegToRad(*o.half_angle);

  if (o.sheartest.empty() && o.flow_function_file.empty() && o.phi_e && o.phi_x) {
    RunAnglesOnly(o, shape, theta);
    return;
  }
  const JenikeInputs in = ReadMaterial(o);
  jk::CriticalOutletOptions co;
  co.arch_factor = jk::ParseArchFactorChoice(o.arch_factor);
  co.flow_factor = o.flow_factor;
  co.gravity = o.gravity;
  const jk::CriticalOutletResult r = jk::ComputeCriticalOutlet(shape, theta, in.material, co);
  const std::vector<std::string> written = WriteCsvOutputs(o, in, r);
  if (o.json)
    PrintJenikeJson(o, in, r, co, shape, written);
  else
    PrintTable(o, in, r, co, shape, written);
}

}  // namespace

void RegisterJenikeCommand(CLI::App& app) {
  auto o = std::make_shared<JenikeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "jenike",
      "Jenike's minimum outlet b_min = H sigma_c,crit / (rho_b g) from a shear test (TOML or CSV,\n"
      "see docs/jenike.md) or from evaluated values. The flow factor ff comes from Jenike's "
      "radial\n"
      "stress field (not a chart); the critical point is where the flow function meets "
      "sigma_1/ff.\n"
      "Angles in degrees, stresses in Pa unless a file says kPa, densities in kg/m^3.");
  cmd->add_option("sheartest", o->sheartest, "shear-test file, .toml or .csv (docs/jenike.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--shape", o->shape,
                  "hopper shape: cone (axisymmetric, b = outlet diameter) or wedge "
                  "(plane flow, b = slot width); default cone")
      ->check(CLI::IsMember({"cone", "wedge"}));
  cmd->add_option_function<double>(
      "--half-angle", [o](const double& v) { o->half_angle = v; },
      "hopper half-angle from the vertical [deg], in (0, 90); required");
  cmd->add_option_function<double>(
      "--phi-e", [o](const double& v) { o->phi_e = v; },
      "effective angle of internal friction phi_e [deg], in (0, 90); "
      "overrides the shear test's phi_e(sigma_1)");
  cmd->add_option_function<double>(
      "--phi-x", [o](const double& v) { o->phi_x = v; },
      "wall friction angle phi_x [deg], in [0, 90); overrides the "
      "shear test's wall points");
  cmd->add_option("--flow-function", o->flow_function_file,
                  "flow function as CSV with columns sigma_1, sigma_c (a unit row Pa|kPa under the "
                  "header, or --unit); replaces the shear test's")
      ->check(CLI::ExistingFile);
  cmd->add_option("--unit", o->unit,
                  "stress unit of a --flow-function CSV without a unit row: Pa or kPa")
      ->check(CLI::IsMember({"Pa", "kPa"}));
  cmd->add_option_function<double>(
      "--bulk-density", [o](const double& v) { o->bulk_density = v; },
      "bulk density rho_b [kg/m^3], > 0; overrides rho_b(sigma_1) of the "
      "shear test");
  cmd->add_option_function<double>(
      "--flow-factor", [o](const double& v) { o->flow_factor = v; },
      "use this flow factor ff [-] (> 0) instead of the radial stress field's");
  cmd->add_option("--flow-function-model", o->flow_function_model,
                  "flow-function fit: auto (smaller rms residual, default), linear "
                  "(sigma_c = a + b sigma_1), power (sigma_c = k (sigma_1/1 kPa)^n)")
      ->check(CLI::IsMember({"auto", "linear", "power"}));
  cmd->add_option("--arch-factor", o->arch_factor,
                  "H(theta) in b_min: jenike (2 + theta/60 cone, 1 + theta/180 wedge; default), "
                  "leung ((130 + theta)/65), tomas ((m+1) sin 2(theta + phi_x))")
      ->check(CLI::IsMember({"jenike", "leung", "tomas"}));
  cmd->add_option("--gravity", o->gravity,
                  "gravitational acceleration g [m/s^2], > 0 (default 9.81)");
  cmd->add_option(
      "--out", o->out_dir,
      "write DIR/flow_function.csv (sigma_1, sigma_c, sigma_c_linear[, sigma_c_power_law] "
      "[Pa]), DIR/ff_line.csv (sigma_1, sigma_1_over_ff [Pa]) and, with a shear test, "
      "DIR/levels.csv (per-level Mohr-circle results)");
  cmd->add_option(
      "--write-ff-table", o->ff_table,
      "write the flow-factor regression table (m, phi_e_deg, phi_x_deg, half_angle_deg, "
      "flow_factor; 0 = no mass-flow field) to FILE; --half-angle then optional");
  cmd->add_flag(
      "--json", o->json,
      "print a JSON object (flow_factor, mass_flow_limit_deg, sigma_c_crit [Pa], b_min [m], "
      "verdict, ...) instead of the table");
  SetRun(*cmd, o, Run);
}

}  // namespace silo::cli
