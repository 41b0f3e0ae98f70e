#include "silo/tomas/drag_law.hpp"

#include <cmath>

namespace silo::tomas {

double SwarmFunctionValue(SwarmFunction swarm, double porosity) {
  switch (swarm) {
    case SwarmFunction::kInversePorosity:
      return 1.0 / porosity;
    case SwarmFunction::kUnity:
      return 1.0;
    case SwarmFunction::kRichardsonZaki:
      return std::pow(porosity, -3.65);
  }
  return 1.0;
}

double KaskasDragCoefficient(double reynolds) {
  return 24.0 / reynolds + 4.0 / std::sqrt(reynolds) + 0.4;
}

DragCoefficients ComputeDragCoefficients(const OutflowParameters& p) {
  const double d = p.particle_diameter;
  const double eta = p.fluid_viscosity;
  const double eps = p.porosity;
  const double rho_s = p.particle_density;
  const double rho_f = p.fluid_density;
  DragCoefficients c;
  switch (p.drag) {
    case DragLaw::kNone:
      break;
    case DragLaw::kLaminar: {
      const double rho = p.neglect_fluid_density_in_drag ? rho_s : rho_s - rho_f;
      c.K = 9.0 * eta * SwarmFunctionValue(p.swarm_function, eps) / (rho * d * d * eps);
      break;
    }
    case DragLaw::kKaskas:
      c.K = 9.0 * eta / (rho_s * d * d);
      c.c15 = 3.0 * std::sqrt(rho_f * eta) / (rho_s * d * std::sqrt(d));
      c.c2 = 0.3 * rho_f / (rho_s * d);
      break;
    case DragLaw::kErgun:
      c.K = p.ergun_linear * eta * (1.0 - eps) / (2.0 * rho_s * eps * eps * d * d);
      c.c2 = p.ergun_quadratic * rho_f / (rho_s * eps * d);
      break;
  }
  c.K *= p.drag_scale;
  c.c15 *= p.drag_scale;
  c.c2 *= p.drag_scale;
  return c;
}

}  // namespace silo::tomas
