#include "silo/dem/material.hpp"

#include <cmath>

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"
#include "silo/dem/normal_hertz.hpp"

namespace silo::dem {

bool Material::IsValid(std::string* error) const {
  return Check(error, youngs_modulus > 0.0, "youngs_modulus", youngs_modulus, "must be > 0 [Pa]") &&
         Check(error, poisson_ratio >= 0.0 && poisson_ratio < 0.5, "poisson_ratio", poisson_ratio,
               "must be in [0, 0.5) [-]") &&
         Check(error, density > 0.0, "density", density, "must be > 0 [kg/m^3]");
}

bool PairProperties::IsValid(std::string* error) const {
  return Check(error, restitution > 0.0 && restitution <= 1.0, "restitution", restitution,
               "must be in (0, 1] [-]") &&
         Check(error, friction >= 0.0, "friction", friction, "must be >= 0 [-]") &&
         Check(error, rolling_friction >= 0.0, "rolling_friction", rolling_friction,
               "must be >= 0 [-]") &&
         Check(error, cohesion_energy_density >= 0.0, "cohesion_energy_density",
               cohesion_energy_density, "must be >= 0 [J/m^3]");
}

double EffectiveYoungsModulus(const Material& a, const Material& b) {
  return 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
}

double EffectiveShearModulus(const Material& a, const Material& b) {
  return 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
}

double DampingBeta(double e) {
  const double l = std::log(e);
  return l / std::sqrt(l * l + kPi * kPi);
}

std::uint16_t MaterialTable::Add(const Material& material, const PairProperties& default_pair) {
  const std::size_t old_n = materials_.size();
  const std::size_t n = old_n + 1;
  std::vector<PairProperties> pairs(n * n, default_pair);
  for (std::size_t a = 0; a < old_n; ++a)
    for (std::size_t b = 0; b < old_n; ++b) pairs[a * n + b] = pairs_[a * old_n + b];
  pairs_ = std::move(pairs);
  materials_.push_back(material);
  derived_.clear();
  return static_cast<std::uint16_t>(old_n);
}

void MaterialTable::SetPair(std::uint16_t a, std::uint16_t b, const PairProperties& properties) {
  const std::size_t n = materials_.size();
  if (a >= n || b >= n) throw InvalidParameters("MaterialTable::SetPair: unknown material id");
  pairs_[a * n + b] = properties;
  pairs_[b * n + a] = properties;
  derived_.clear();
}

const PairProperties& MaterialTable::properties(std::uint16_t a, std::uint16_t b) const {
  return pairs_.at(static_cast<std::size_t>(a) * materials_.size() + b);
}

bool MaterialTable::IsValid(std::string* error) const {
  if (materials_.empty()) {
    if (error) *error = "materials: at least one material is required";
    return false;
  }
  for (const auto& m : materials_) {
    std::string e;
    if (!m.IsValid(&e)) {
      if (error) *error = "material '" + m.name + "': " + e;
      return false;
    }
  }
  const std::size_t n = materials_.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a; b < n; ++b) {
      std::string e;
      if (!pairs_[a * n + b].IsValid(&e)) {
        if (error) *error = "pair '" + materials_[a].name + "'-'" + materials_[b].name + "': " + e;
        return false;
      }
    }
  return true;
}

void MaterialTable::Finalize() {
  RequireValid(*this);
  const std::size_t n = materials_.size();
  derived_.assign(n * n, {});
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      const auto& pp = pairs_[a * n + b];
      PairParameters& d = derived_[a * n + b];
      d.youngs_eff = EffectiveYoungsModulus(materials_[a], materials_[b]);
      d.shear_eff = EffectiveShearModulus(materials_[a], materials_[b]);
      d.restitution = pp.restitution;
      d.beta = DampingBeta(pp.restitution);
      d.damping_normal = TsujiDampingConstant(d.beta, 2.0 * d.youngs_eff);
      d.damping_tangential = TsujiDampingConstant(d.beta, 8.0 * d.shear_eff);
      d.friction = pp.friction;
      d.rolling_friction = pp.rolling_friction;
      d.cohesion = pp.cohesion_energy_density;
    }
}

}  // namespace silo::dem
