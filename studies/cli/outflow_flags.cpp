#include "outflow_flags.hpp"

#include <fmt/format.h>

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"
#include "silo/tomas/outflow_parameters_io.hpp"

namespace silo::cli {
namespace {

using tomas::OutflowParameters;

struct NumericFlag {
  const char* key;
  const char* help;
  double OutflowParameters::*field;
};

const std::vector<NumericFlag>& NumericFlags() {
  static const std::vector<NumericFlag> flags = {
      {"outlet_width", "outlet diameter (cone) or slot width (wedge) b [m] (default 0.02)",
       &OutflowParameters::outlet_width},
      {"b_min", "minimum outlet width without arching [m] (default 0)", &OutflowParameters::b_min},
      {"half_angle", "hopper half-angle from the vertical [deg] (default 10)", nullptr},
      {"slot_length", "wedge slot length used for the mass flow [m] (default 1)",
       &OutflowParameters::slot_length},
      {"particle_diameter", "particle diameter d_p [m] (default 0.5e-3)",
       &OutflowParameters::particle_diameter},
      {"particle_density", "particle (solid) density rho_s [kg/m^3] (default 1190)",
       &OutflowParameters::particle_density},
      {"porosity", "bulk porosity at the outlet eps [-] (default 0.40)",
       &OutflowParameters::porosity},
      {"fluid_viscosity", "fluid dynamic viscosity eta_f [Pa s] (default 17.1e-6, air)",
       &OutflowParameters::fluid_viscosity},
      {"fluid_density", "fluid density rho_f [kg/m^3] (default 1.29, air)",
       &OutflowParameters::fluid_density},
      {"pressure_gradient",
       "applied air-pressure gradient against the outflow dp/dH [Pa/m] (default 0)",
       &OutflowParameters::pressure_gradient},
      {"gravity", "gravitational acceleration g [m/s^2] (default 9.81)",
       &OutflowParameters::gravity},
      {"drag_scale", "multiplier on the drag term [-] (default 1)", &OutflowParameters::drag_scale},
      {"ergun_linear", "Ergun viscous coefficient [-] (default 150)",
       &OutflowParameters::ergun_linear},
      {"ergun_quadratic", "Ergun inertial coefficient [-] (default 1.75)",
       &OutflowParameters::ergun_quadratic},
  };
  return flags;
}

std::string FlagOf(const std::string& key) {
  std::string flag = "--" + key;
  for (char& c : flag)
    if (c == '_') c = '-';
  return flag;
}

}  // namespace

void AddOutflowFlags(CLI::App* cmd, const std::shared_ptr<OutflowFlags>& flags, bool with_t76) {
  for (const NumericFlag& f : NumericFlags()) {
    const std::string key = f.key;
    cmd->add_option_function<double>(
        FlagOf(key), [flags, key](const double& v) { flags->numbers[key] = v; }, f.help);
  }
  cmd->add_option("--shape", flags->shape,
                  "hopper shape: cone (m = 1) or wedge (m = 0, plane flow)")
      ->check(CLI::IsMember({"cone", "wedge"}));
  cmd->add_option(
         "--drag", flags->drag,
         "gas drag: laminar (paper, default), kaskas (Eqs. 7-9, CVODES), ergun (bed), none")
      ->check(CLI::IsMember({"none", "laminar", "kaskas", "ergun"}));
  cmd->add_option("--swarm-function", flags->swarm,
                  "swarm function B(eps) of the laminar drag: inverse_porosity (default), unity, "
                  "richardson_zaki")
      ->check(CLI::IsMember({"inverse_porosity", "unity", "richardson_zaki"}));
  if (with_t76) {
    cmd->add_option_function<double>(
        "--t76", [flags](const double& v) { flags->t76 = v; },
        "prescribe t76 [s] instead of predicting it from geometry and drag");
  }
}

OutflowParameters BuildOutflowParameters(const OutflowFlags& o, const OutflowParameters& base) {
  OutflowParameters p = base;
  if (!o.file.empty()) p = tomas::ReadOutflowParametersFile(o.file);
  for (const NumericFlag& f : NumericFlags()) {
    const auto given = o.numbers.find(f.key);
    if (given == o.numbers.end()) continue;
    if (f.field == nullptr)
      p.hopper_half_angle = DegToRad(given->second);  // half_angle [deg]
    else
      p.*(f.field) = given->second;
  }
  if (!o.shape.empty()) p.shape = *tomas::ParseHopperShape(o.shape);
  if (!o.drag.empty()) p.drag = *tomas::ParseDragLaw(o.drag);
  if (!o.swarm.empty()) p.swarm_function = *tomas::ParseSwarmFunction(o.swarm);
  if (o.t76) p.t76 = *o.t76;
  std::string message;
  if (!p.IsValid(&message)) {
    const auto [field, rule] = SplitValidationMessage(message);
    const std::string key = tomas::InputKeyOfField(field);
    const auto given = o.numbers.find(key);
    if (given != o.numbers.end())
      throw InputError(InputLocation{}, FlagOf(key), fmt::format("{}", given->second), rule);
    if (key == "t76" && o.t76)
      throw InputError(InputLocation{}, "--t76", fmt::format("{}", *o.t76), rule);
    throw InputError(InputLocation{o.file, 0}, key, "", rule);
  }
  return p;
}

nlohmann::json OutflowParametersJson(const OutflowParameters& p) {
  nlohmann::json j = {{"outlet_width", p.outlet_width},
                      {"b_min", p.b_min},
                      {"half_angle_deg", RadToDeg(p.hopper_half_angle)},
                      {"shape", tomas::ToString(p.shape)},
                      {"particle_diameter", p.particle_diameter},
                      {"particle_density", p.particle_density},
                      {"porosity", p.porosity},
                      {"fluid_viscosity", p.fluid_viscosity},
                      {"fluid_density", p.fluid_density},
                      {"pressure_gradient", p.pressure_gradient},
                      {"gravity", p.gravity},
                      {"drag", tomas::ToString(p.drag)},
                      {"swarm_function", tomas::ToString(p.swarm_function)},
                      {"drag_scale", p.drag_scale}};
  if (p.shape == tomas::HopperShape::kWedge) j["slot_length"] = p.slot_length;
  if (p.t76) j["t76_prescribed"] = *p.t76;
  return j;
}

}  // namespace silo::cli
