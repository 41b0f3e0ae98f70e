#include "silo/tomas/outflow_parameters_io.hpp"

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::tomas {

std::string InputKeyOfField(const std::string& field) {
  return field == "hopper_half_angle" ? "half_angle" : field;
}

void ReadOutflowParameters(const InputTable& t, OutflowParameters* p) {
  p->outlet_width = t.GetDouble("outlet_width", p->outlet_width);
  p->b_min = t.GetDouble("b_min", p->b_min);
  p->hopper_half_angle = DegToRad(t.GetDouble("half_angle", RadToDeg(p->hopper_half_angle)));
  p->shape = *ParseHopperShape(t.GetChoice("shape", {"cone", "wedge"}, ToString(p->shape)));
  p->slot_length = t.GetDouble("slot_length", p->slot_length);
  p->particle_diameter = t.GetDouble("particle_diameter", p->particle_diameter);
  p->particle_density = t.GetDouble("particle_density", p->particle_density);
  p->porosity = t.GetDouble("porosity", p->porosity);
  p->fluid_viscosity = t.GetDouble("fluid_viscosity", p->fluid_viscosity);
  p->fluid_density = t.GetDouble("fluid_density", p->fluid_density);
  p->pressure_gradient = t.GetDouble("pressure_gradient", p->pressure_gradient);
  p->gravity = t.GetDouble("gravity", p->gravity);
  p->drag =
      *ParseDragLaw(t.GetChoice("drag", {"none", "laminar", "kaskas", "ergun"}, ToString(p->drag)));
  p->swarm_function = *ParseSwarmFunction(
      t.GetChoice("swarm_function", {"inverse_porosity", "unity", "richardson_zaki"},
                  ToString(p->swarm_function)));
  p->neglect_fluid_density_in_drag =
      t.GetBool("neglect_fluid_density_in_drag", p->neglect_fluid_density_in_drag);
  p->ergun_linear = t.GetDouble("ergun_linear", p->ergun_linear);
  p->ergun_quadratic = t.GetDouble("ergun_quadratic", p->ergun_quadratic);
  p->drag_scale = t.GetDouble("drag_scale", p->drag_scale);
  if (auto t76 = t.OptionalDouble("t76")) p->t76 = *t76;
  t.RejectUnknownKeys();

  std::string message;
  if (!p->IsValid(&message)) {
    const auto [field, rule] = SplitValidationMessage(message);
    const std::string key = InputKeyOfField(field);
    if (t.Has(key)) t.Fail(key, rule);
    throw InputError(t.Where(), key, "", "(default value) " + rule);
  }
}

OutflowParameters ReadOutflowParametersFile(const std::string& path) {
  OutflowParameters p;
  ReadOutflowParameters(InputTable::ParseFile(path), &p);
  return p;
}

}  // namespace silo::tomas
