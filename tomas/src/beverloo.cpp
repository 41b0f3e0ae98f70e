#include "silo/tomas/beverloo.hpp"

#include <cmath>
#include <numbers>

#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::tomas {

bool BeverlooParameters::IsValid(std::string* error) const {
  const double half_pi = std::numbers::pi / 2;
  return Check(error, outlet_diameter > 0, "outlet_diameter", outlet_diameter, "must be > 0 [m]") &&
         Check(error, particle_diameter > 0, "particle_diameter", particle_diameter,
               "must be > 0 [m]") &&
         Check(error, outlet_diameter > shape_coefficient * particle_diameter, "outlet_diameter",
               outlet_diameter, "must exceed k d (the empty annulus) for any flow") &&
         Check(error, bulk_density > 0, "bulk_density", bulk_density, "must be > 0 [kg/m^3]") &&
         Check(error, discharge_coefficient > 0, "discharge_coefficient", discharge_coefficient,
               "must be > 0") &&
         Check(error, shape_coefficient >= 0, "shape_coefficient", shape_coefficient,
               "must be >= 0") &&
         Check(error, gravity > 0, "gravity", gravity, "must be > 0 [m/s^2]") &&
         Check(error, hopper_half_angle >= 0 && hopper_half_angle < half_pi, "hopper_half_angle",
               hopper_half_angle, "must be in [0, pi/2) rad") &&
         Check(error, stagnant_zone_angle > 0 && stagnant_zone_angle < half_pi,
               "stagnant_zone_angle", stagnant_zone_angle, "must be in (0, pi/2) rad");
}

double RoseTanakaFactor(const BeverlooParameters& p) {
  RequireValid(p);
  if (p.hopper_half_angle == 0.0 ||
      p.hopper_half_angle >= std::numbers::pi / 2 - p.stagnant_zone_angle)
    return 1.0;
  return std::pow(std::tan(p.hopper_half_angle) * std::tan(p.stagnant_zone_angle), -0.35);
}

double BeverlooMassFlow(const BeverlooParameters& p) {
  const double free = p.outlet_diameter - p.shape_coefficient * p.particle_diameter;
  return RoseTanakaFactor(p) * p.discharge_coefficient * p.bulk_density * std::sqrt(p.gravity) *
         std::pow(free, 2.5);
}

double BeverlooMeanOutletVelocity(const BeverlooParameters& p) {
  const double area = std::numbers::pi * p.outlet_diameter * p.outlet_diameter / 4.0;
  return BeverlooMassFlow(p) / (p.bulk_density * area);
}

}  // namespace silo::tomas
