// Parameters of the TOMAS non-stationary hopper outflow model (the paper's Eq. 1; J. Tomas,
// "Trichterauslegung", Eqs. 4.193-4.195, 4.290-4.323; models.md section 1).
//
// Contract: a plain struct with SI defaults for the paper's case (b = 20 mm cone, half-angle 10
// deg, d = 0.5 mm, rho_s = 1190 kg/m^3, air). IsValid() checks every physical range and names the
// field, its value and the rule. b_min >= b is valid: it is a result (no discharge, arching), which
// the model reports instead of throwing. Angles are radians inside; the CLI and files take degrees.
#pragma once

#include <optional>
#include <string>

namespace silo::tomas {

/// Converging hopper geometry: m = 1 for a cone (b = outlet diameter), m = 0 for a wedge (plane
/// flow, b = slot width).
enum class HopperShape { kCone, kWedge };

/// Gas drag on the outflowing bulk. kLaminar is the paper's linear term (closed form exists);
/// kKaskas applies the per-particle drag of the paper's Eqs. (7)-(9) to the bulk; kErgun is an
/// Ergun (Darcy + Forchheimer) bed drag for air percolating the moving bed. The last two need the
/// ODE solver (no closed form in general).
enum class DragLaw { kNone, kLaminar, kKaskas, kErgun };

/// Tomas' swarm (permeability) function B(eps) in K = 9 eta B(eps) / ((rho_s - rho_f) d^2 eps).
/// Its exact form was not recovered from the source (models.md): kInversePorosity (B = 1/eps) is
/// the default and reproduces the paper's printed term with "g" read as "9"; kUnity is B = 1;
/// kRichardsonZaki is B = eps^(-3.65), a common swarm correction (Richardson & Zaki 1954, n
/// = 4.65).
enum class SwarmFunction { kInversePorosity, kUnity, kRichardsonZaki };

struct OutflowParameters {
  // Hopper
  double outlet_width = 0.02;  ///< b: outlet diameter (cone) or slot width (wedge) [m]
  double b_min = 0.0;          ///< minimum outlet width without arching [m] (>= 0)
  double hopper_half_angle = 0.17453292519943295;  ///< theta, from the vertical [rad], in (0, pi/2)
  HopperShape shape = HopperShape::kCone;
  double slot_length = 1.0;  ///< wedge only: slot length for the mass flow [m]

  // Particles and bulk
  double particle_diameter = 0.5e-3;  ///< d_p [m]
  double particle_density = 1190.0;   ///< rho_s [kg/m^3]
  double porosity = 0.40;             ///< eps: bulk porosity at the outlet [-], in (0, 1)

  // Fluid and driving forces
  double fluid_viscosity = 17.1e-6;  ///< eta_f [Pa s] (>= 0; 0 means vacuum)
  double fluid_density = 1.29;       ///< rho_f [kg/m^3] (>= 0, < rho_s)
  double pressure_gradient = 0.0;    ///< dp_a/dH: applied air-pressure gradient against the
                                     ///< outflow [Pa/m]; 0 for an open hopper
  double gravity = 9.81;             ///< g [m/s^2]

  // Model choices
  DragLaw drag = DragLaw::kLaminar;
  SwarmFunction swarm_function = SwarmFunction::kInversePorosity;
  /// true: the paper's form K = 9 eta B(eps)/(rho_s d^2 eps) (rho_f neglected, the default);
  /// false: Tomas' general form with (rho_s - rho_f).
  bool neglect_fluid_density_in_drag = true;
  double ergun_linear = 150.0;    ///< Ergun's viscous coefficient [-] (Darcy/Kozeny part)
  double ergun_quadratic = 1.75;  ///< Ergun's inertial coefficient [-] (0: Darcy only)
  double drag_scale = 1.0;        ///< multiplier on the drag term [-] (a fit parameter)

  /// If set, t76 is prescribed (fitted) instead of predicted from geometry and drag, as in the
  /// paper's use of Eq. (1): the convective term becomes C = (1/t76^2 - K^2)/A. [s]
  std::optional<double> t76;

  /// Returns true if all fields are in range; otherwise false with the first broken rule in
  /// *error (field, value and rule).
  bool IsValid(std::string* error) const;
};

/// m in Tomas' formulas: 1 for a cone, 0 for a wedge.
int ShapeExponent(HopperShape shape);

// Names used in files, flags and JSON.
std::string ToString(HopperShape shape);
std::string ToString(DragLaw drag);
std::string ToString(SwarmFunction swarm);
/// Parse the names above; return std::nullopt for unknown names.
std::optional<HopperShape> ParseHopperShape(const std::string& name);
std::optional<DragLaw> ParseDragLaw(const std::string& name);
std::optional<SwarmFunction> ParseSwarmFunction(const std::string& name);

}  // namespace silo::tomas
