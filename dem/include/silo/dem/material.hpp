// Materials and the per-pair contact parameters derived from them (LIGGGHTS 3.8
// `global_properties.cpp`, models.md section 4).
//
// A Material holds bulk properties (E, nu, rho). Everything that belongs to a *pair* of materials
// (restitution, friction, rolling friction, cohesion energy density) is set per pair in a
// MaterialTable, exactly as LIGGGHTS' `coefficientRestitution`, `coefficientFriction` and
// `cohesionEnergyDensity` matrices. Walls carry a material id from the same table, so the
// particle-wall cohesion k and friction are simply the (particle material, wall material) entry.
// MaterialTable::Pair() returns the derived, immutable PairParameters the kernel reads:
//   1/Y* = (1 - nu_i^2)/Y_i + (1 - nu_j^2)/Y_j
//   1/G* = 2 (2 - nu_i)(1 + nu_i)/Y_i + 2 (2 - nu_j)(1 + nu_j)/Y_j
//   beta = ln(e) / sqrt(ln(e)^2 + pi^2)   (Tsuji et al. 1992 damping constant, <= 0)
//   damping_normal = -2 sqrt(5/6) beta sqrt(2 Y*)
//   damping_tangential = -2 sqrt(5/6) beta sqrt(8 G*)
//   (the per-pair factors of the two damping coefficients, normal_hertz.hpp)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace silo::dem {

struct Material {
  std::string name = "glass";
  double youngs_modulus = 5.0e7;  ///< E [Pa] (> 0)
  double poisson_ratio = 0.3;     ///< nu [-] (0 <= nu < 0.5)
  double density = 2500.0;        ///< rho [kg/m^3] (> 0)
  bool IsValid(std::string* error) const;
};

/// Properties of a contact between two materials, as the user sets them.
struct PairProperties {
  double restitution = 0.85;             ///< e [-] in (0, 1]
  double friction = 0.5;                 ///< Coulomb mu [-] (>= 0)
  double rolling_friction = 0.0;         ///< mu_r [-] (>= 0), used only by rolling models
  double cohesion_energy_density = 0.0;  ///< k of Eq. (6) [J/m^3] (>= 0)
  bool IsValid(std::string* error) const;
  bool operator==(const PairProperties&) const = default;
};

/// Derived parameters of one material pair, read by the contact kernel.
struct PairParameters {
  double youngs_eff = 0.0;          ///< Y* [Pa]
  double shear_eff = 0.0;           ///< G* [Pa]
  double beta = 0.0;                ///< ln(e)/sqrt(ln(e)^2+pi^2) [-], <= 0
  double damping_normal = 0.0;      ///< -2 sqrt(5/6) beta sqrt(2 Y*) [Pa^(1/2)], >= 0
  double damping_tangential = 0.0;  ///< -2 sqrt(5/6) beta sqrt(8 G*) [Pa^(1/2)], >= 0
  double restitution = 1.0;         ///< e [-]
  double friction = 0.0;            ///< mu [-]
  double rolling_friction = 0.0;    ///< mu_r [-]
  double cohesion = 0.0;            ///< k [J/m^3]
};

double EffectiveYoungsModulus(const Material& a, const Material& b);  ///< Y* [Pa]
double EffectiveShearModulus(const Material& a, const Material& b);   ///< G* [Pa]
double DampingBeta(double restitution);                               ///< beta [-]

/// Materials plus the symmetric matrix of pair properties. Build it, then call Finalize().
class MaterialTable {
 public:
  /// Adds a material; returns its id. Every pair with existing materials gets `default_pair`.
  std::uint16_t Add(const Material& material, const PairProperties& default_pair = {});
  /// Sets the properties of the (a, b) pair (symmetric).
  void SetPair(std::uint16_t a, std::uint16_t b, const PairProperties& properties);
  const Material& material(std::uint16_t id) const { return materials_.at(id); }
  std::size_t size() const { return materials_.size(); }
  const PairProperties& properties(std::uint16_t a, std::uint16_t b) const;
  /// Derived parameters (valid after Finalize()).
  const PairParameters& Pair(std::uint16_t a, std::uint16_t b) const {
    return derived_[static_cast<std::size_t>(a) * materials_.size() + b];
  }
  /// Validates everything (throws silo::InvalidParameters naming the material or pair) and
  /// computes the derived table.
  void Finalize();
  bool IsValid(std::string* error) const;

 private:
  std::vector<Material> materials_;
  std::vector<PairProperties> pairs_;    // n x n, symmetric
  std::vector<PairParameters> derived_;  // n x n, symmetric
};

}  // namespace silo::dem
