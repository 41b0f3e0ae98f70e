#include "silo/tomas/outflow_parameters.hpp"

#include <cmath>
#include <numbers>

#include "silo/core/validation.hpp"

namespace silo::tomas {

bool OutflowParameters::IsValid(std::string* error) const {
  const double half_pi = std::numbers::pi / 2;
  return Check(error, outlet_width > 0, "outlet_width", outlet_width, "must be > 0 [m]") &&
         Check(error, b_min >= 0, "b_min", b_min, "must be >= 0 [m]") &&
         Check(error, hopper_half_angle > 0 && hopper_half_angle < half_pi, "hopper_half_angle",
               hopper_half_angle, "must be in (0, pi/2) rad, i.e. (0, 90) degrees") &&
         Check(error, slot_length > 0, "slot_length", slot_length, "must be > 0 [m]") &&
         Check(error, particle_diameter > 0, "particle_diameter", particle_diameter,
               "must be > 0 [m]") &&
         Check(error, particle_density > 0, "particle_density", particle_density,
               "must be > 0 [kg/m^3]") &&
         Check(error, porosity > 0 && porosity < 1, "porosity", porosity, "must be in (0, 1)") &&
         Check(error, fluid_viscosity >= 0, "fluid_viscosity", fluid_viscosity,
               "must be >= 0 [Pa s]") &&
         Check(error, fluid_density >= 0, "fluid_density", fluid_density,
               "must be >= 0 [kg/m^3]") &&
         Check(error, fluid_density < particle_density, "fluid_density", fluid_density,
               "must be below particle_density (the particles must sink)") &&
         Check(error, std::isfinite(pressure_gradient), "pressure_gradient", pressure_gradient,
               "must be finite [Pa/m]") &&
         Check(error, gravity > 0, "gravity", gravity, "must be > 0 [m/s^2]") &&
         Check(error, ergun_linear >= 0, "ergun_linear", ergun_linear, "must be >= 0") &&
         Check(error, ergun_quadratic >= 0, "ergun_quadratic", ergun_quadratic, "must be >= 0") &&
         Check(error, drag_scale >= 0, "drag_scale", drag_scale, "must be >= 0") &&
         Check(error, !t76 || *t76 > 0, "t76", t76.value_or(0.0), "must be > 0 [s] when given") &&
         // Upper bounds far beyond any hopper keep every derived number finite (v_st ~ sqrt(g b),
         // mass flow ~ rho b^2.5): above them the closed form overflows into inf or NaN outputs.
         Check(error, outlet_width <= 1e3, "outlet_width", outlet_width,
               "must be <= 1000 m (no hopper is larger)") &&
         Check(error, b_min <= 1e3, "b_min", b_min, "must be <= 1000 m (no hopper is larger)") &&
         Check(error, slot_length <= 1e4, "slot_length", slot_length, "must be <= 1e4 m") &&
         Check(error, particle_diameter <= 1.0, "particle_diameter", particle_diameter,
               "must be <= 1 m") &&
         Check(error, particle_density <= 1e5, "particle_density", particle_density,
               "must be <= 1e5 kg/m^3 (osmium is 22,600)") &&
         Check(error, fluid_viscosity <= 1e6, "fluid_viscosity", fluid_viscosity,
               "must be <= 1e6 Pa s") &&
         Check(error, std::abs(pressure_gradient) <= 1e9, "pressure_gradient", pressure_gradient,
               "must satisfy |dp/dH| <= 1e9 Pa/m") &&
         Check(error, gravity <= 1e4, "gravity", gravity, "must be <= 1e4 m/s^2") &&
         Check(error, !t76 || *t76 <= 1e6, "t76", t76.value_or(0.0), "must be <= 1e6 s when given");
}

int ShapeExponent(HopperShape shape) { return shape == HopperShape::kCone ? 1 : 0; }

std::string ToString(HopperShape shape) { return shape == HopperShape::kCone ? "cone" : "wedge"; }

std::string ToString(DragLaw drag) {
  switch (drag) {
    case DragLaw::kNone:
      return "none";
    case DragLaw::kLaminar:
      return "laminar";
    case DragLaw::kKaskas:
      return "kaskas";
    case DragLaw::kErgun:
      return "ergun";
  }
  return "?";
}

std::string ToString(SwarmFunction swarm) {
  switch (swarm) {
    case SwarmFunction::kInversePorosity:
      return "inverse_porosity";
    case SwarmFunction::kUnity:
      return "unity";
    case SwarmFunction::kRichardsonZaki:
      return "richardson_zaki";
  }
  return "?";
}

std::optional<HopperShape> ParseHopperShape(const std::string& name) {
  if (name == "cone") return HopperShape::kCone;
  if (name == "wedge") return HopperShape::kWedge;
  return std::nullopt;
}

std::optional<DragLaw> ParseDragLaw(const std::string& name) {
  for (DragLaw d : {DragLaw::kNone, DragLaw::kLaminar, DragLaw::kKaskas, DragLaw::kErgun})
    if (ToString(d) == name) return d;
  return std::nullopt;
}

std::optional<SwarmFunction> ParseSwarmFunction(const std::string& name) {
  for (SwarmFunction s :
       {SwarmFunction::kInversePorosity, SwarmFunction::kUnity, SwarmFunction::kRichardsonZaki})
    if (ToString(s) == name) return s;
  return std::nullopt;
}

}  // namespace silo::tomas
