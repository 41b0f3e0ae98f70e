// Physical constants and the toolkit's defaults for the surrounding fluid (air, as in Table 1 of
// the paper: rho_F = 1.29 kg/m^3, mu_F = 17.1 uPa s).
#pragma once

#include <numbers>

namespace silo {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kStandardGravity = 9.81;  ///< g [m/s^2] (the paper's value)
inline constexpr double kAirDensity = 1.29;       ///< rho_F [kg/m^3] (paper, Table 1)
inline constexpr double kAirViscosity = 17.1e-6;  ///< eta_F [Pa s] (paper, Table 1)

constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace silo
